"""Quasi-random Saltelli/Sobol design over the six controls (SALib), kept in design order."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from SALib.sample import sobol as sobol_sample

from .controls import CONTROLS, NAMES, K, values_to_bins


def salib_problem() -> dict:
    """SALib problem over the controls; mode is sampled on [0, 3) and floored to 0, 1, 2."""
    bounds = [[c.low, c.high + 1.0] if c.discrete else [c.low, c.high] for c in CONTROLS]
    return {"num_vars": K, "names": list(NAMES), "bounds": bounds}


def rows_per_sample(calc_second_order: bool = True) -> int:
    """Rows per base sample of a Saltelli design: 2D+2 with second order, D+2 without."""
    return 2 * K + 2 if calc_second_order else K + 2


@dataclass(frozen=True)
class Design:
    """A Saltelli design: `values[r]` are the controls of design row r (mode integral, angles in rad)."""

    n: int
    seed: int
    values: np.ndarray
    calc_second_order: bool = True

    @property
    def bins(self) -> np.ndarray:
        """Bin of each design value, (rows, 6)."""
        return values_to_bins(self.values)

    def __len__(self) -> int:
        return len(self.values)


def sobol_design(n: int, seed: int, calc_second_order: bool = True) -> Design:
    """Saltelli design with n base samples: n*(2D+2) rows (1960 for the paper's n=140)."""
    if n < 2:
        raise ValueError(f"n must be at least 2, got {n}")
    raw = sobol_sample.sample(salib_problem(), n, calc_second_order=calc_second_order, scramble=True, seed=seed)
    return Design(n=n, seed=seed, values=to_controls(raw), calc_second_order=calc_second_order)


def to_controls(raw: np.ndarray) -> np.ndarray:
    """Map SALib samples to control values: floor mode into 0..2, clip to the ranges."""
    values = np.array(raw, dtype=float)
    for i, c in enumerate(CONTROLS):
        if c.discrete:
            values[:, i] = np.minimum(np.floor(values[:, i]), c.high)
        values[:, i] = np.clip(values[:, i], c.low, c.high)
    return values
