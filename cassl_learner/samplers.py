"""Control samplers. Each returns, for every control, the bin, its continuous value and the rule code.

`probs` is one array per control (Table I order) of per-bin success probabilities p_ij for the chosen
patch. Bins picked by a rule map to their centre (controls.Control.bin_value); quasi-random and fixed
values are kept as given and binned.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .controls import BINS, CONTROLS, NAMES, K, check_values, index_of, values_to_bins

EPSILON_POST = 0.15
EPSILON_PRE = 0.7


class Rule(IntEnum):
    """Which rule chose a control (GraspTrial.RULE_*)."""

    QUASI_RANDOM = 0
    RANDOM = 1
    GREEDY = 2
    EPSILON_RANDOM = 3
    UNCERTAINTY = 4
    FIXED = 5


@dataclass(frozen=True)
class Choice:
    """Chosen controls: bins (6,) int64, values (6,) float, rules (6,) uint8."""

    bins: np.ndarray
    values: np.ndarray
    rules: np.ndarray


def _from_bins(bins: Sequence[int], rules: Sequence[Rule]) -> Choice:
    values = np.array([c.bin_value(int(b)) for c, b in zip(CONTROLS, bins)])
    return Choice(np.asarray(bins, dtype=np.int64), values, np.asarray(rules, dtype=np.uint8))


def _from_values(values: np.ndarray, rule: Rule) -> Choice:
    values = np.asarray(values, dtype=float)
    check_values(values)
    return Choice(values_to_bins(values), values.copy(), np.full(K, rule, dtype=np.uint8))


def _check_probs(probs: Sequence[np.ndarray]) -> None:
    if len(probs) != K or any(np.shape(p) != (n,) for p, n in zip(probs, BINS)):
        raise ValueError(f"probs must be {K} arrays of sizes {BINS}, got {[np.shape(p) for p in probs]}")


def quasi_random(values: np.ndarray) -> Choice:
    """A Sobol design row, as given."""
    return _from_values(values, Rule.QUASI_RANDOM)


def fixed(values: np.ndarray) -> Choice:
    """Values given by the caller."""
    return _from_values(values, Rule.FIXED)


def random(rng: np.random.Generator) -> Choice:
    """A uniformly random bin for every control."""
    return _from_bins([int(rng.integers(n)) for n in BINS], [Rule.RANDOM] * K)


def greedy(probs: Sequence[np.ndarray]) -> Choice:
    """The most probable bin of every control."""
    _check_probs(probs)
    return _from_bins([int(np.argmax(p)) for p in probs], [Rule.GREEDY] * K)


def uncertainty_bin(p: np.ndarray) -> int:
    """argmax_j p_j (1 - p_j): the bin whose success probability is nearest 0.5 (first on ties)."""
    p = np.asarray(p, dtype=float)
    return int(np.argmax(p * (1.0 - p)))


def _epsilon_pick(p: np.ndarray, epsilon: float, rng: np.random.Generator) -> tuple[int, Rule]:
    if rng.random() < epsilon:
        return int(rng.integers(len(p))), Rule.EPSILON_RANDOM
    return int(np.argmax(p)), Rule.GREEDY


def epsilon_greedy(probs: Sequence[np.ndarray], epsilon: float | Sequence[float], rng: np.random.Generator) -> Choice:
    """Per control: a random bin with probability epsilon (one value, or one per control), else the best bin."""
    _check_probs(probs)
    eps = np.broadcast_to(np.asarray(epsilon, dtype=float), (K,))
    picks = [_epsilon_pick(p, e, rng) for p, e in zip(probs, eps)]
    return _from_bins([b for b, _ in picks], [r for _, r in picks])


def cassl_stage(
    probs: Sequence[np.ndarray],
    order: Sequence[str],
    stage: int,
    rng: np.random.Generator,
    epsilon_post: float = EPSILON_POST,
    epsilon_pre: float = EPSILON_PRE,
) -> Choice:
    """Algorithm 1 at stage k (1-based): controls learned before k are epsilon_post-greedy, control k
    takes the uncertainty bin, controls after k are epsilon_pre-greedy."""
    _check_probs(probs)
    if sorted(order) != sorted(NAMES):
        raise ValueError(f"order must name each control once, got {list(order)}")
    if not 1 <= stage <= K:
        raise ValueError(f"stage must be 1..{K}, got {stage}")
    position = {index_of(name): pos for pos, name in enumerate(order, 1)}
    bins, rules = [], []
    for i, p in enumerate(probs):
        if position[i] == stage:
            b, r = uncertainty_bin(p), Rule.UNCERTAINTY
        else:
            b, r = _epsilon_pick(p, epsilon_post if position[i] < stage else epsilon_pre, rng)
        bins.append(b)
        rules.append(r)
    return _from_bins(bins, rules)
