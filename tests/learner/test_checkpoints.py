from dataclasses import replace

import numpy as np
import pytest
import torch

from cassl_learner.checkpoints import CheckpointError, load_checkpoint, save_checkpoint, train_digest
from cassl_learner.inference import predict
from cassl_learner.network import NetworkConfig, PolicyNet
from cassl_learner.training import TrainConfig

CONFIG = TrainConfig(NetworkConfig("compact", 32), epochs=3, seed=4)
ORDER = ("height", "theta", "force", "mode", "alpha", "beta")


@pytest.fixture
def saved(tmp_path):
    model = PolicyNet(CONFIG.network)
    path = tmp_path / "stage2.pt"
    save_checkpoint(path, model, CONFIG, "abc123", 2, ORDER)
    return path, model


def test_round_trip(saved):
    path, model = saved
    ck = load_checkpoint(path, expect=CONFIG.network)
    assert (ck.train, ck.data_digest, ck.stage, ck.curriculum) == (CONFIG, "abc123", 2, ORDER)
    images = np.random.default_rng(0).integers(0, 255, (3, 32, 32, 3), dtype=np.uint8)
    for a, b in zip(predict(model, images), predict(ck.model, images)):
        np.testing.assert_allclose(a, b, rtol=1e-6)


def test_mismatched_network(saved):
    path, _ = saved
    with pytest.raises(CheckpointError, match="network mismatch.*trunk 'compact' != 'alexnet'"):
        load_checkpoint(path, expect=NetworkConfig("alexnet", 32))
    with pytest.raises(CheckpointError, match="bins"):
        load_checkpoint(path, expect=NetworkConfig("compact", 32, bins=(20, 10, 10, 5, 3, 10)))


def test_damaged_files(saved, tmp_path):
    path, _ = saved
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(path.read_bytes()[:200])
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(truncated)
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"\x00not a checkpoint" * 10)
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(garbage)
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        load_checkpoint(tmp_path / "missing.pt")
    other = tmp_path / "other.pt"
    torch.save({"weights": 1}, other)
    with pytest.raises(CheckpointError, match="not a cassl-policy/1 checkpoint"):
        load_checkpoint(other)


def test_weights_that_do_not_fit(saved, tmp_path):
    path, _ = saved
    blob = torch.load(path, weights_only=True)
    blob["state_dict"].pop("heads.0.3.weight")
    bad = tmp_path / "bad.pt"
    torch.save(blob, bad)
    with pytest.raises(CheckpointError, match="weights do not fit"):
        load_checkpoint(bad)


def test_model_must_match_its_config(tmp_path):
    with pytest.raises(CheckpointError, match="model is"):
        save_checkpoint(tmp_path / "x.pt", PolicyNet(NetworkConfig("compact", 48)), CONFIG, "d", 0, ORDER)


@pytest.mark.parametrize("change", [
    {"epochs": 4}, {"lr": 3e-4}, {"batch_size": 32}, {"new_weight": 1.0}, {"val_fraction": 0.3}, {"seed": 5},
    {"network": replace(CONFIG.network, dropout=0.3)}, {"device": "cuda"},
])
def test_trained_as_names_the_settings_and_the_data(saved, change):
    ck = load_checkpoint(saved[0])
    assert ck.train_digest == train_digest(CONFIG) and ck.trained_as(CONFIG, "abc123")
    assert not ck.trained_as(CONFIG, "other")
    assert not ck.trained_as(replace(CONFIG, **change), "abc123")


def test_checkpoint_without_train_digest_loads_but_is_never_reused(saved, tmp_path):
    blob = torch.load(saved[0], weights_only=True)
    del blob["train_digest"]
    old = tmp_path / "old.pt"
    torch.save(blob, old)
    ck = load_checkpoint(old, expect=CONFIG.network)
    assert ck.train == CONFIG and ck.train_digest is None and not ck.trained_as(CONFIG, "abc123")


def test_an_interrupted_save_leaves_the_previous_checkpoint_whole(saved, monkeypatch):
    path, model = saved
    before = path.read_bytes()
    real_save = torch.save

    def interrupted(obj, f):  # a SIGINT half way through writing the file
        real_save(obj, f)
        with open(f, "r+b") as handle:
            handle.truncate(100)
        raise KeyboardInterrupt

    monkeypatch.setattr(torch, "save", interrupted)
    with pytest.raises(KeyboardInterrupt):
        save_checkpoint(path, model, CONFIG, "newdata", 3, ORDER)
    assert path.read_bytes() == before
    assert load_checkpoint(path, expect=CONFIG.network).data_digest == "abc123"
