"""Curriculum ranking by the paper's Eqn. 2, chosen iteratively over the remaining controls.

E(Psi) = sum_{i in Psi} (ST_i - S1_i) + sum_{i in Psi} sum_{j in Omega - Psi} |S2_ij|

Omega is read as the controls still remaining at the step (all six at the first step), so the
interaction term counts only interactions with controls not yet learned. Every non-empty subset of
Omega is scored; the minimum is taken, ties broken by the smaller subset, then by the subset that is
first in Table I order. The chosen subset's controls enter the order by ascending ST - S1 (ties:
Table I order). Steps repeat until no control remains. NaN or infinite indices raise
NonFiniteIndexError.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .controls import NAMES, index_of
from .sensitivity import Indices

TIE_TOLERANCE = 1e-12


@dataclass(frozen=True)
class Step:
    """One ranking step: the remaining controls, the chosen subset and its E value."""

    remaining: tuple[str, ...]
    chosen: tuple[str, ...]
    energy: float


@dataclass(frozen=True)
class Curriculum:
    """Control order for the stages, with the steps that produced it (empty for a fixed order)."""

    order: tuple[str, ...]
    steps: tuple[Step, ...] = ()

    def describe(self) -> str:
        """Human-readable steps, one a line, then the order."""
        lines = [
            f"step {n}: remaining [{', '.join(s.remaining)}] -> chose [{', '.join(s.chosen)}] E = {s.energy:.4f}"
            for n, s in enumerate(self.steps, 1)
        ]
        if not self.steps:
            lines.append("fixed order (given by the user)")
        lines.append(f"order: [{', '.join(self.order)}]")
        return "\n".join(lines)


def energy(indices: Indices, subset: tuple[int, ...], omega: tuple[int, ...]) -> float:
    """Eqn. 2 for a subset Psi of the controls omega (indices into Table I order)."""
    rest = [j for j in omega if j not in subset]
    higher = sum(indices.st[i] - indices.s1[i] for i in subset)
    pairs = sum(abs(indices.s2[i, j]) for i in subset for j in rest)
    return float(higher + pairs)


def rank(indices: Indices) -> Curriculum:
    """Iterate Eqn. 2 over all non-empty subsets of the remaining controls until none remain."""
    indices.require_finite()
    remaining = tuple(range(len(NAMES)))
    order: list[int] = []
    steps: list[Step] = []
    while remaining:
        best, best_e = None, np.inf
        for size in range(1, len(remaining) + 1):
            for subset in combinations(remaining, size):  # size, then Table I order: the tie-breaks
                e = energy(indices, subset, remaining)
                if e < best_e - TIE_TOLERANCE:
                    best, best_e = subset, e
        chosen = sorted(best, key=lambda i: (indices.st[i] - indices.s1[i], i))
        steps.append(Step(tuple(NAMES[i] for i in remaining), tuple(NAMES[i] for i in chosen), best_e))
        order.extend(chosen)
        remaining = tuple(i for i in remaining if i not in best)
    return Curriculum(tuple(NAMES[i] for i in order), tuple(steps))


def importance_first(indices: Indices) -> Curriculum:
    """The controls by decreasing total effect ST (ties in Table I order): the study's alternative to Eqn. 2."""
    indices.require_finite()
    order = sorted(range(len(NAMES)), key=lambda i: (-float(indices.st[i]), i))
    return Curriculum(tuple(NAMES[i] for i in order))


def fixed_order(names: list[str] | tuple[str, ...]) -> Curriculum:
    """A user-given order; must name every control exactly once."""
    for name in names:
        index_of(name)
    if sorted(names) != sorted(NAMES):
        raise ValueError(f"a fixed order must name each of {', '.join(NAMES)} exactly once, got {', '.join(names)}")
    return Curriculum(tuple(names))
