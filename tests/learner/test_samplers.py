import re
from pathlib import Path

import numpy as np
import pytest

from cassl_learner.controls import BINS, bins_to_values
from cassl_learner.samplers import (
    Rule,
    cassl_stage,
    epsilon_greedy,
    fixed,
    greedy,
    quasi_random,
    random,
    uncertainty_bin,
)

MSG = Path(__file__).resolve().parents[2] / "cassl_msgs" / "msg" / "GraspTrial.msg"
ORDER = ["height", "theta", "force", "mode", "alpha", "beta"]


def probs(seed=0):
    rng = np.random.default_rng(seed)
    return [rng.random(n) for n in BINS]


def test_rule_codes_match_the_message():
    codes = dict(re.findall(r"uint8 RULE_(\w+)=(\d+)", MSG.read_text()))
    assert {r.name: r.value for r in Rule} == {k: int(v) for k, v in codes.items()}


def test_uncertainty_picks_p_nearest_half():
    assert uncertainty_bin(np.array([0.9, 0.2, 0.45, 0.6, 0.05])) == 2
    assert uncertainty_bin(np.array([0.1, 0.5, 0.5])) == 1  # first on ties


def test_greedy_and_values():
    p = probs()
    c = greedy(p)
    np.testing.assert_array_equal(c.bins, [int(np.argmax(x)) for x in p])
    np.testing.assert_allclose(c.values, bins_to_values(c.bins))
    assert set(c.rules) == {Rule.GREEDY}


def test_random_is_seeded_and_uniform():
    a = random(np.random.default_rng(5))
    assert np.array_equal(a.bins, random(np.random.default_rng(5)).bins)
    draws = np.array([random(np.random.default_rng(s)).bins[4] for s in range(600)])
    assert np.all(np.abs(np.bincount(draws) / 600 - 1 / 3) < 0.06)
    assert set(a.rules) == {Rule.RANDOM}


def test_quasi_random_and_fixed_keep_the_values():
    values = np.array([0.1, 0.05, -0.2, 0.33, 2.0, 59.0])
    q = quasi_random(values)
    np.testing.assert_array_equal(q.values, values)
    np.testing.assert_array_equal(q.bins, [10, 6, 3, 1, 2, 19])
    assert set(q.rules) == {Rule.QUASI_RANDOM} and set(fixed(values).rules) == {Rule.FIXED}
    with pytest.raises(ValueError, match="force"):
        fixed(np.array([0, 0, 0, 0, 0, 61.0]))


def test_epsilon_greedy_per_dimension():
    p = probs()
    rng = np.random.default_rng(0)
    assert set(epsilon_greedy(p, 0.0, rng).rules) == {Rule.GREEDY}
    assert set(epsilon_greedy(p, 1.0, rng).rules) == {Rule.EPSILON_RANDOM}
    mixed = epsilon_greedy(p, [0, 0, 0, 1, 1, 1], rng)
    np.testing.assert_array_equal(mixed.rules, [2, 2, 2, 3, 3, 3])


def test_cassl_stage_rules_and_rates():
    p = probs()
    rng = np.random.default_rng(1)
    rules = np.array([cassl_stage(p, ORDER, 3, rng).rules for _ in range(2000)])
    # stage 3 learns force (index 5); height, theta came before; mode, alpha, beta come after
    assert np.all(rules[:, 5] == Rule.UNCERTAINTY)
    before = (rules[:, [3, 0]] == Rule.EPSILON_RANDOM).mean()
    after = (rules[:, [4, 1, 2]] == Rule.EPSILON_RANDOM).mean()
    assert abs(before - 0.15) < 0.02 and abs(after - 0.7) < 0.02
    c = cassl_stage(p, ORDER, 3, np.random.default_rng(1))
    assert c.bins[5] == uncertainty_bin(p[5])
    a, b = (cassl_stage(p, ORDER, 2, np.random.default_rng(9)) for _ in range(2))
    np.testing.assert_array_equal(a.bins, b.bins)


def test_bad_arguments():
    with pytest.raises(ValueError, match="stage must be 1..6"):
        cassl_stage(probs(), ORDER, 0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="order must name each control once"):
        cassl_stage(probs(), ORDER[:5], 1, np.random.default_rng(0))
    with pytest.raises(ValueError, match="probs must be 6 arrays"):
        greedy(probs()[:5])
