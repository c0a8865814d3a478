"""How stable the Eqn. 2 ranking is: resample the batch's base samples (bootstrap), re-rank each time.

A Saltelli batch is N base samples of 2K + 2 trials each; a resample draws N base samples with replacement
(whole blocks, so each stays a valid Saltelli sample), re-estimates the indices (from the trials, or from a
surrogate refitted to the resampled trials) and ranks them by Eqn. 2 and by decreasing ST. Reported: how
often each control comes first, how often the full order of the original batch recurs, and how often the
most frequent order occurs.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from cassl_learner.controls import NAMES
from cassl_learner.curriculum import importance_first, rank
from cassl_learner.design import Design, rows_per_sample
from cassl_learner.sensitivity import Indices, SensitivityError, analyze, surrogate_indices
from cassl_learner.surrogates import fit


def _indices(design: Design, y: np.ndarray, source: str, seed: int, surrogate_n: int, surrogate: str) -> Indices:
    if source == "trials":
        return analyze(design, y, num_resamples=2, seed=seed)
    return surrogate_indices(fit(surrogate, design.values, y), surrogate_n, seed, num_resamples=2)


def _orders(indices: Indices) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return rank(indices).order, importance_first(indices).order


def ranking_stability(design: Design, outcomes: np.ndarray, source: str, resamples: int, seed: int,
                      surrogate_n: int = 512, surrogate: str = "additive") -> dict:
    """Bootstrap the base samples `resamples` times; the Eqn. 2 and importance-first orders' frequencies."""
    if source not in ("trials", "surrogate"):
        raise ValueError(f"source must be 'trials' or 'surrogate', not {source!r}")
    block = rows_per_sample(design.calc_second_order)
    y = np.asarray(outcomes, dtype=float).reshape(design.n, block)
    values = design.values.reshape(design.n, block, -1)
    original = _orders(_indices(design, y.ravel(), source, seed, surrogate_n, surrogate))
    rng = np.random.default_rng([seed, resamples])
    orders: list[tuple[tuple[str, ...], tuple[str, ...]]] = []
    failed = 0
    for _ in range(resamples):
        pick = rng.integers(design.n, size=design.n)
        resampled = Design(design.n, design.seed, values[pick].reshape(len(design), -1), design.calc_second_order)
        try:
            orders.append(_orders(_indices(resampled, y[pick].ravel(), source, seed, surrogate_n, surrogate)))
        except (SensitivityError, ValueError):  # a resample without variance, or non-finite indices
            failed += 1
    out: dict = {"source": source, "resamples": resamples, "failed": failed}
    for name, which in (("eqn2", 0), ("importance_first", 1)):
        found = [o[which] for o in orders]
        common, count = Counter(found).most_common(1)[0] if found else ((), 0)
        out[name] = {
            "order": list(original[which]),
            "first": {c: sum(o[0] == c for o in found) / max(len(found), 1) for c in NAMES},
            "same_order": sum(o == original[which] for o in found) / max(len(found), 1),
            "most_common": list(common), "most_common_share": count / max(len(found), 1),
        }
    return out
