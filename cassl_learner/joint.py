"""The joint head: one success logit for a patch and a whole control vector, and the search for its best vector.

The paper's heads (network.PolicyNet's `marginal` head) score each control's bins alone, each averaged over the
other controls as the training data drew them: a quasi-random batch teaches every head the best bin under random
others, and the greedy choice then combines six such bins, which is not the best vector where controls interact
(the best closing direction depends on the mode, docs/results/theta_sweep). The joint head is p(success | patch,
controls): fc6's features and an encoding of the six controls (theta as the cosine and sine of it and of twice it,
the mode one-hot, the others scaled to [-1, 1]) through two hidden layers to one logit, trained on the applied
vector's outcome alone.

To answer as the marginal heads do (one probability per bin of each control, what the samplers, the policy's answer
and the records hold), the head finds its best vector per patch, `best_vectors`, and reports each control's slice
through it: p_ij is the success of the best vector with control i set to bin j. The greedy choice of those slices is
the best vector found, and a patch's score (the mean of its controls' best bins) is that vector's success.
The search is deterministic: a fixed screen of candidate vectors, then coordinate ascent from the best few.
"""
from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from .controls import BINS, CONTROLS, K

ENCODING = 11  # theta: cos, sin, cos 2x, sin 2x; alpha, beta, height, force scaled; mode one-hot (3)
SCREEN = 1024  # candidate vectors scored per patch before the ascent
STARTS = 4  # best screened vectors the ascent starts from
SWEEPS = 4  # at most this many passes over the six controls
SCREEN_SEED = 20260101  # the screen is the same for every patch, request and model


def _tables() -> list[torch.Tensor]:
    """Per control, the encoding columns of each of its bins: (bins_i, ENCODING) rows."""
    tables = []
    for i, c in enumerate(CONTROLS):
        t = torch.zeros(c.bins, ENCODING)
        for j in range(c.bins):
            v = c.bin_value(j)
            if c.name == "theta":
                t[j, :4] = torch.tensor([math.cos(v), math.sin(v), math.cos(2 * v), math.sin(2 * v)])
            elif c.discrete:
                t[j, 8 + j] = 1.0
            else:
                column = {"alpha": 4, "beta": 5, "height": 6, "force": 7}[c.name]
                t[j, column] = 2.0 * (v - c.low) / (c.high - c.low) - 1.0
        tables.append(t)
    return tables


TABLES = _tables()


def encode(bins: torch.Tensor) -> torch.Tensor:
    """(..., 6) int64 bins -> (..., ENCODING) float encodings (the sum of each control's columns)."""
    out = TABLES[0].to(bins.device)[bins[..., 0]]
    for i in range(1, K):
        out = out + TABLES[i].to(bins.device)[bins[..., i]]
    return out


class JointHead(nn.Module):
    """fc6 features and a control encoding -> hidden (ReLU, dropout) -> hidden (ReLU) -> one logit."""

    def __init__(self, width: int, hidden: int, dropout: float) -> None:
        super().__init__()
        self.features = nn.Linear(width, hidden)
        self.controls = nn.Linear(ENCODING, hidden, bias=False)
        self.rest = nn.Sequential(nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(hidden, hidden),
                                  nn.ReLU(inplace=True), nn.Linear(hidden, 1))

    def forward(self, features: torch.Tensor, bins: torch.Tensor) -> torch.Tensor:
        """features (N, W) and bins (N, M, 6) -> logits (N, M): M vectors per patch."""
        h = self.features(features).unsqueeze(1) + self.controls(encode(bins))
        return self.rest(h).squeeze(-1)


def screen_vectors() -> torch.Tensor:
    """The fixed screen: SCREEN bin vectors drawn uniformly, (SCREEN, 6)."""
    rng = np.random.default_rng(SCREEN_SEED)
    return torch.from_numpy(np.stack([rng.integers(0, n, SCREEN) for n in BINS], axis=1))


def best_vectors(score, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Per patch, the best vector found and its logit: score(bins (n, M, 6)) -> logits (n, M).

    The screen's STARTS best vectors each climb control by control (every bin of one control, the others
    held) until a pass changes nothing or SWEEPS passes are done; the best of the climbs wins (first on ties)."""
    screen = screen_vectors()
    logits = score(screen.unsqueeze(0).expand(n, -1, -1))
    current = screen[logits.topk(STARTS, dim=1).indices]  # (n, STARTS, 6)
    value = score(current)
    for _ in range(SWEEPS):
        changed = False
        for i, bins in enumerate(BINS):
            trial = current.unsqueeze(2).repeat(1, 1, bins, 1)  # (n, STARTS, bins, 6)
            trial[..., i] = torch.arange(bins)
            z = score(trial.reshape(n, -1, K)).reshape(n, STARTS, bins)
            best = z.argmax(dim=2)
            better = z.gather(2, best.unsqueeze(2)).squeeze(2) > value
            if bool(better.any()):
                changed = True
                current[..., i] = torch.where(better, best, current[..., i])
                value = torch.where(better, z.gather(2, best.unsqueeze(2)).squeeze(2), value)
        if not changed:
            break
    winner = value.argmax(dim=1)
    rows = torch.arange(n)
    return current[rows, winner], value[rows, winner]


def slices(score, vectors: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Per control i, the logits (n, bins_i) of each vector with control i set to each of its bins."""
    out = []
    for i, bins in enumerate(BINS):
        trial = vectors.unsqueeze(1).repeat(1, bins, 1)
        trial[..., i] = torch.arange(bins)
        out.append(score(trial))
    return tuple(out)
