"""Synthetic grasp patches whose success depends on a known subset of bins.

Objects are reddish or bluish squares with noise. P(success) = 0.5 * theta_ok + 0.5 * R[height bin],
theta_ok = theta bin < 10 on red objects and >= 10 on blue ones, R = 0, .25, .5, .75, 1; the other
four controls do not matter. So the theta head should give 0.75 on the right half of its bins and 0.25
on the other, and the height head 0.25 + 0.5 R: greedy bin 4, uncertainty bin 2 (p = 0.5).
"""
import numpy as np

from cassl_learner.controls import BINS
from cassl_learner.datasets import TrialDataset

HEIGHT_RATE = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
COLOURS = np.array([[200, 40, 40], [40, 40, 200]])


def objects(prefix: str, n: int) -> list[tuple[str, bool, float]]:
    """(name, is_red, shade) for n objects, alternating red and blue."""
    return [(f"{prefix}{i}", i % 2 == 0, 0.7 + 0.03 * i) for i in range(n)]


def theta_ok(red: np.ndarray, theta_bin: np.ndarray) -> np.ndarray:
    return np.where(red, theta_bin < 10, theta_bin >= 10)


def make(n: int, pool: list, seed: int, size: int = 32, stage: int = 0) -> tuple[TrialDataset, np.ndarray]:
    """n examples drawn from the object pool with uniform bins; returns the dataset and is_red per example."""
    rng = np.random.default_rng(seed)
    which = rng.integers(len(pool), size=n)
    red = np.array([pool[o][1] for o in which])
    shade = np.array([pool[o][2] for o in which])
    colour = COLOURS[np.where(red, 0, 1)] * shade[:, None]
    images = np.clip(colour[:, None, None, :] + rng.normal(0, 20, (n, size, size, 3)), 0, 255).astype(np.uint8)
    bins = np.stack([rng.integers(b, size=n) for b in BINS], axis=1)
    p = 0.5 * theta_ok(red, bins[:, 0]) + 0.5 * HEIGHT_RATE[bins[:, 3]]
    success = (rng.random(n) < p).astype(np.float32)
    names = np.array([pool[o][0] for o in which])
    return TrialDataset(images, bins.astype(np.int64), success, names, np.full(n, stage, dtype=np.int64)), red
