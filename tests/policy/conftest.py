"""Shared set-up for the policy tests: two tiny compact-trunk checkpoints."""
from __future__ import annotations

import pytest
import torch
from policy_helpers import tiny_data

from cassl_learner.checkpoints import save_checkpoint
from cassl_learner.controls import NAMES
from cassl_learner.network import NetworkConfig
from cassl_learner.training import TrainConfig, train_stage


@pytest.fixture(scope="session")
def checkpoints(tmp_path_factory) -> tuple:
    """Two checkpoints (stage 0 and stage 1) of a compact 32 px network, trained for one epoch each."""
    torch.set_num_threads(2)
    folder = tmp_path_factory.mktemp("models")
    paths = []
    for stage in (0, 1):
        config = TrainConfig(NetworkConfig("compact", 32), epochs=1, lr=1e-3, seed=stage)
        data = tiny_data(stage)
        model, _ = train_stage(data, config)
        path = folder / f"stage{stage}.pt"
        save_checkpoint(path, model, config, data.digest(), stage, NAMES)
        paths.append(path)
    return tuple(paths)
