"""Training: the learning acceptance test and the stage mechanics.

Learning test (compact trunk, 32 px, 2,500 training examples from 20 objects, 8 epochs, lr 1e-3, ~8 s):
on 300 patches of 6 unseen objects the greedy theta bin lies in the succeeding half for >= 95% of
patches, predicted p is within 0.1 (mean absolute error) of the true per-bin success rates for theta
and height, and the uncertainty sampler picks height bin 2 (true p = 0.5) for >= 90% of patches while
greedy picks bin 4 (p = 0.75).
"""
from dataclasses import replace

import numpy as np
import pytest
import torch
from learner_synthetic import HEIGHT_RATE, make, objects, theta_ok

from cassl_learner.datasets import DatasetError, concatenate
from cassl_learner.inference import predict
from cassl_learner.network import NetworkConfig
from cassl_learner.samplers import uncertainty_bin
from cassl_learner.training import TrainConfig, draw_epoch, split_by_object, train_stage

CONFIG = TrainConfig(NetworkConfig("compact", 32), epochs=8, lr=1e-3, batch_size=64, seed=0)


@pytest.fixture(scope="module")
def trained():
    torch.manual_seed(0)
    data, _ = make(2500, objects("o", 20), seed=0)
    return train_stage(data, CONFIG)


def test_learns_the_known_bins(trained):
    model, history = trained
    test, red = make(300, objects("t", 6), seed=1)
    probs = predict(model, test.images)
    theta, height = probs[0], probs[3]
    true_theta = 0.25 + 0.5 * theta_ok(red[:, None], np.arange(20)[None, :])
    assert np.mean(theta_ok(red, theta.argmax(axis=1))) >= 0.95
    assert np.abs(theta - true_theta).mean() < 0.1
    assert np.abs(height - (0.25 + 0.5 * HEIGHT_RATE)).mean() < 0.1
    assert np.mean([uncertainty_bin(p) == 2 for p in height]) >= 0.9
    assert np.mean(height.argmax(axis=1) == 4) >= 0.9
    assert history[-1]["val_loss"] < history[0]["val_loss"]


def test_fine_tuning_next_stage(trained):
    model, _ = trained
    old, _ = make(400, objects("o", 20), seed=2)
    new, _ = make(100, objects("o", 20), seed=3, stage=1)
    tuned, history = train_stage(concatenate([old, new]), replace(CONFIG, epochs=1), model=model)
    assert tuned is model and len(history) == 1
    with pytest.raises(ValueError, match="config asks for"):
        train_stage(old, TrainConfig(NetworkConfig("compact", 48), epochs=1), model=model)


def test_new_stage_drawn_two_and_a_half_times_as_often():
    stages = np.array([0] * 800 + [1] * 200)
    draws = np.concatenate([draw_epoch(stages, 2.5, torch.Generator().manual_seed(s)) for s in range(20)])
    assert abs(np.mean(stages[draws] == 1) - 500 / 1300) < 0.01  # 2.5*200 / (2.5*200 + 800)


def test_split_by_object_is_disjoint_and_seeded():
    names = np.repeat([f"o{i}" for i in range(10)], 5)
    train, val = split_by_object(names, 0.2, seed=3)
    assert set(names[train]).isdisjoint(names[val]) and len(set(names[val])) == 2
    np.testing.assert_array_equal(val, split_by_object(names, 0.2, seed=3)[1])
    assert len(split_by_object(names[:5], 0.2, seed=3)[1]) == 0  # one object: no validation split


@pytest.mark.parametrize("value, word", [(1.0, "succeeded"), (0.0, "failed")])
def test_constant_batch_is_an_error(value, word):
    data, _ = make(20, objects("o", 4), seed=0)
    data.success[:] = value
    with pytest.raises(DatasetError, match=f"all 20 training trials {word}"):
        train_stage(data, CONFIG)
