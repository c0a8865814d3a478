"""Policies that do not look at the image, scored on the same placements as the learned models.

- a blind network (NetworkConfig(blind=True)) trained on the same data: it learns which controls work on average;
- a constant control vector (e.g. a learned model's most frequent greedy choice): `constant_policy`.
Neither tells patches apart, so inference takes its first sampled centre: a random patch in the box.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import torch

from .checkpoints import save_checkpoint
from .controls import BINS, CONTROLS, K
from .network import NetworkConfig, PolicyNet
from .training import TrainConfig

CONSTANT_LOGIT = 8.0  # sigmoid(8) = 0.9997 for the chosen bin, 0.0003 for the others


def constant_policy(network: NetworkConfig, bins: Sequence[int]) -> PolicyNet:
    """A blind network whose greedy choice is `bins` (one per control) for every image and patch: the paper's heads
    whatever `network` has, its other settings (input size, the box's centre alone) kept."""
    bins = [int(b) for b in bins]
    if len(bins) != K or any(not 0 <= b < n for b, n in zip(bins, BINS)):
        raise ValueError(f"a constant policy needs one bin per control ({', '.join(c.name for c in CONTROLS)}) "
                         f"within {BINS}, got {bins}")
    model = PolicyNet(replace(network, blind=True, head="marginal", pessimism=0.0), pretrained=False)
    with torch.no_grad():
        for head, b in zip(model.heads, bins):
            fc8 = head[-1]
            fc8.weight.zero_()
            fc8.bias.fill_(-CONSTANT_LOGIT)
            fc8.bias[b] = CONSTANT_LOGIT
    return model.eval()


def modal_bins(bins: np.ndarray) -> np.ndarray:
    """The most frequent bin of each control over chosen controls (N, 6), lowest bin on ties."""
    bins = np.asarray(bins, dtype=np.int64)
    if bins.ndim != 2 or bins.shape[1] != K or len(bins) == 0:
        raise ValueError(f"expected chosen bins (N, {K}) with N >= 1, got shape {bins.shape}")
    return np.array([np.bincount(bins[:, i], minlength=n).argmax() for i, n in enumerate(BINS)], dtype=np.int64)


def save_constant_policy(path, train: TrainConfig, bins: Sequence[int]) -> None:
    """A checkpoint of `constant_policy(train.network, bins)` (one network, whatever `train.members` says); its
    data digest names the bins, not a dataset."""
    bins = [int(b) for b in bins]
    model = constant_policy(train.network, bins)
    save_checkpoint(path, model, replace(train, network=model.config, members=1), f"constant:{bins}", 0, ())
