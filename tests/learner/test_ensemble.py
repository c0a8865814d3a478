"""Ensembles and keep_best: K networks trained with seeds seed .. seed + K - 1 answer with the mean of their
probabilities; member k is exactly the network one training with seed + k gives (from scratch, and fine-tuned
from a model); a checkpoint keeps them all; a config of one network keeps its old digest. keep_best returns the
epoch with the lowest validation loss."""
from dataclasses import replace

import numpy as np
import pytest
import torch
from learner_synthetic import make, objects

from cassl_learner.checkpoints import CheckpointError, load_checkpoint, save_checkpoint, train_digest
from cassl_learner.datasets import concatenate
from cassl_learner.inference import predict
from cassl_learner.network import Ensemble, NetworkConfig, PolicyNet
from cassl_learner.training import TrainConfig, evaluate, split_by_object, train_stage

CONFIG = TrainConfig(NetworkConfig("compact", 32), epochs=1, lr=1e-3, batch_size=64, seed=3)
IMAGES = np.random.default_rng(0).integers(0, 255, (5, 32, 32, 3), dtype=np.uint8)


@pytest.fixture(scope="module")
def data():
    return make(96, objects("o", 6), seed=0)[0]


def _same(a, b) -> None:
    for x, y in zip(predict(a, IMAGES), predict(b, IMAGES)):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-7)


def test_members_are_the_seeds_trainings_and_answer_with_their_mean(data):
    ensemble, history = train_stage(data, replace(CONFIG, members=2))
    assert isinstance(ensemble, Ensemble) and [row["member"] for row in history] == [0, 1]
    singles = [train_stage(data, replace(CONFIG, seed=CONFIG.seed + k))[0] for k in range(2)]
    for member, single in zip(ensemble.members, singles):
        _same(member, single)
    mean = [np.mean(ps, axis=0) for ps in zip(*(predict(s, IMAGES) for s in singles))]
    for got, want in zip(predict(ensemble, IMAGES), mean):
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-6)


def test_fine_tuning_copies_a_model_for_each_member_and_tunes_an_ensembles_own(data):
    start = PolicyNet(CONFIG.network)
    before = predict(start, IMAGES)
    new = make(32, objects("o", 6), seed=1, stage=1)[0]
    aggregate = concatenate([data, new])
    tuned, _ = train_stage(aggregate, replace(CONFIG, members=2), model=start)
    for x, y in zip(before, predict(start, IMAGES)):
        np.testing.assert_array_equal(x, y)  # the start model itself is left as it was
    _same(tuned.members[1], train_stage(aggregate, replace(CONFIG, seed=CONFIG.seed + 1), model=_copy(start))[0])
    with pytest.raises(ValueError, match="ensemble of 2, config asks for 3"):
        train_stage(aggregate, replace(CONFIG, members=3), model=tuned)
    with pytest.raises(ValueError, match="ensemble of 2, config asks for one network"):
        train_stage(aggregate, CONFIG, model=tuned)


def _copy(model: PolicyNet) -> PolicyNet:
    clone = PolicyNet(model.config, pretrained=False)
    clone.load_state_dict(model.state_dict())
    return clone


def test_a_checkpoint_keeps_every_member_and_refuses_a_count_that_does_not_fit(tmp_path):
    config = replace(CONFIG, members=3)
    torch.manual_seed(0)
    ensemble = Ensemble([PolicyNet(config.network, pretrained=False).eval() for _ in range(3)])
    save_checkpoint(tmp_path / "e.pt", ensemble, config, "d", 0, ())
    loaded = load_checkpoint(tmp_path / "e.pt")
    assert isinstance(loaded.model, Ensemble) and len(loaded.model.members) == 3 and loaded.train == config
    _same(loaded.model, ensemble)
    with pytest.raises(CheckpointError, match="3 networks but the train config says 2"):
        save_checkpoint(tmp_path / "f.pt", ensemble, replace(CONFIG, members=2), "d", 0, ())
    blob = torch.load(tmp_path / "e.pt", weights_only=True)
    blob["members"] = blob["members"][:2]
    torch.save(blob, tmp_path / "g.pt")
    with pytest.raises(CheckpointError, match="2 networks, but its train config says 3"):
        load_checkpoint(tmp_path / "g.pt")
    assert "members" not in CONFIG.to_dict() and train_digest(CONFIG) != train_digest(config)


def test_keep_best_returns_the_epoch_with_the_lowest_validation_loss(data):
    """Fine-tuning with a learning rate far too high: with keep_best the start (epoch 0) or the best epoch
    comes back, never a worse one."""
    config = replace(CONFIG, epochs=2, lr=0.5)
    start = train_stage(data, CONFIG)[0]
    kept, history = train_stage(data, replace(config, keep_best=True), model=_copy(start))
    _, val_idx = split_by_object(data.objects, config.val_fraction, config.seed)
    val = data.subset(val_idx)
    losses = [evaluate(start, val)["loss"]] + [row["val_loss"] for row in history]
    assert abs(evaluate(kept, val)["loss"] - min(losses)) < 1e-5
    assert "keep_best" not in CONFIG.to_dict() and replace(CONFIG, keep_best=True).to_dict()["keep_best"] is True
