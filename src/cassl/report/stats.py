"""Interval estimates and paired tests for success rates."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95% by default); (0, 1) for no trials."""
    if trials <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= trials:
        raise ValueError(f"{successes} successes out of {trials} trials")
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def rate_with_interval(successes: int, trials: int) -> dict:
    """{"successes", "trials", "rate", "ci95": [low, high]}, rounded for reports."""
    low, high = wilson_interval(successes, trials)
    return {"successes": successes, "trials": trials, "rate": round(successes / trials, 4) if trials else None,
            "ci95": [round(low, 4), round(high, 4)]}


def mcnemar_exact(a_only: int, b_only: int) -> float:
    """Two-sided exact McNemar p-value from the discordant pairs (A succeeded alone, B succeeded alone)."""
    from scipy.stats import binomtest

    n = a_only + b_only
    return 1.0 if n == 0 else float(binomtest(a_only, n, 0.5).pvalue)


def paired_equivalence(a_only: int, b_only: int, pairs: int, margin: float) -> dict:
    """Two one-sided exact tests that A's and B's success rates on the same pairs differ by less than `margin`
    (a rate): conditional on the discordant pairs m = a_only + b_only, a_only ~ Binomial(m, pi), and the difference
    (a_only - b_only) / pairs lies within the margin for pi in ((1 - margin pairs / m) / 2, (1 + margin pairs / m)
    / 2). Each p rejects one side; `equivalent` when both are below 0.05 (with m <= margin pairs no difference
    beyond the margin is possible: both p are 0)."""
    from scipy.stats import binomtest

    if pairs <= 0 or not 0 < margin < 1 or a_only < 0 or b_only < 0 or a_only + b_only > pairs:
        raise ValueError(f"need 0 <= discordant <= pairs > 0 and 0 < margin < 1, got {a_only}, {b_only}, {pairs}, "
                         f"{margin}")
    m = a_only + b_only
    half = margin * pairs / m / 2 if m else math.inf
    low, high = 0.5 - half, 0.5 + half
    p_low = 0.0 if low <= 0 else float(binomtest(a_only, m, low, alternative="greater").pvalue)
    p_high = 0.0 if high >= 1 else float(binomtest(a_only, m, high, alternative="less").pvalue)
    return {"difference": (a_only - b_only) / pairs, "margin": margin, "pairs": pairs, "a_only": a_only,
            "b_only": b_only, "p_lower": p_low, "p_upper": p_high, "equivalent": max(p_low, p_high) < 0.05}


def paired_difference(a: Sequence[int], b: Sequence[int], resamples: int = 10000, seed: int = 0) -> dict:
    """Success of A minus B on the same placements (0/1 each): the difference, its 95% bootstrap interval
    over placements (percentile), the discordant counts and the exact McNemar p-value.

    Several strata (replicates on the same placements) are given as 2-D arrays, one row each: the placements
    are resampled jointly across rows, the difference is the mean over rows and the McNemar test pools the
    discordant pairs of all rows (a test stratified by row)."""
    x, y = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
    if x.shape != y.shape or x.shape[1] == 0:
        raise ValueError(f"paired outcomes need the same non-empty shape, got {x.shape} and {y.shape}")
    d = x - y
    rng = np.random.default_rng(seed)
    picks = rng.integers(d.shape[1], size=(resamples, d.shape[1]))
    boot = d[:, picks].mean(axis=2).mean(axis=0)
    a_only, b_only = int((d > 0).sum()), int((d < 0).sum())
    return {"difference": round(float(d.mean()), 4),
            "ci95": [round(float(np.percentile(boot, 2.5)), 4), round(float(np.percentile(boot, 97.5)), 4)],
            "a_only": a_only, "b_only": b_only, "pairs": int(d.size), "mcnemar_p": mcnemar_exact(a_only, b_only)}


def mean_interval(values: Sequence[float], bounds: tuple[float, float] = (0.0, 1.0)) -> dict:
    """The mean of per-replicate values with its 95% t interval, clipped to `bounds`, the range the quantity
    can take (a rate's [0, 1], a difference of rates' [-1, 1]); no interval for a single value."""
    from scipy.stats import t

    v = np.asarray(values, dtype=float)
    m = float(v.mean())
    if len(v) < 2:
        return {"mean": round(m, 4), "ci95": None, "n": len(v)}
    half = float(t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    low, high = max(m - half, bounds[0]), min(m + half, bounds[1])
    return {"mean": round(m, 4), "ci95": [round(low, 4), round(high, 4)], "n": len(v)}
