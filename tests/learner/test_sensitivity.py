"""Sensitivity analysis against functions with analytically known Sobol indices, at N = 1024 (14,336 rows)."""
import json
import math

import numpy as np
import pytest

from cassl_learner.controls import CONTROLS
from cassl_learner.design import Design, sobol_design
from cassl_learner.sensitivity import Indices, SensitivityError, analyze, compare, surrogate_indices
from cassl_learner.surrogates import fit_pairwise_surrogate, fit_surrogate

N = 1024


def unit(values):
    return np.stack([(values[:, i] - c.low) / (c.high - c.low) for i, c in enumerate(CONTROLS)], axis=1)


def within(estimate, conf, truth):
    return np.all(np.abs(estimate - truth) <= conf + 1e-9)


@pytest.fixture(scope="module")
def design():
    return sobol_design(N, seed=7)


def test_ishigami(design):
    # Ishigami (a=7, b=0.1) on x1=theta, x2=force, x3=height, each mapped to [-pi, pi].
    a, b = 7.0, 0.1
    x = unit(design.values) * 2 * math.pi - math.pi
    y = np.sin(x[:, 0]) + a * np.sin(x[:, 5]) ** 2 + b * x[:, 3] ** 4 * np.sin(x[:, 0])
    var = a**2 / 8 + b * math.pi**4 / 5 + b**2 * math.pi**8 / 18 + 0.5
    v1, v2, v13 = 0.5 * (1 + b * math.pi**4 / 5) ** 2, a**2 / 8, b**2 * math.pi**8 * (1 / 18 - 1 / 50)
    s1 = np.array([v1, 0, 0, 0, 0, v2]) / var
    st = np.array([v1 + v13, 0, 0, v13, 0, v2]) / var
    ix = analyze(design, y, seed=1)
    assert within(ix.s1, ix.s1_conf, s1)
    assert within(ix.st, ix.st_conf, st)
    assert abs(ix.s2[0, 3] - v13 / var) <= ix.s2_conf[0, 3]
    assert ix.s2[3, 0] == ix.s2[0, 3] and np.isnan(ix.s2[2, 2])
    assert ix.n == N and ix.dropped == ()


def test_additive(design):
    u = unit(design.values)
    ix = analyze(design, u[:, 0] + 2 * u[:, 3] + 3 * u[:, 5], seed=1)
    truth = np.array([1, 0, 0, 4, 0, 9]) / 14  # a_i^2 / sum a^2; additive: ST = S1, S2 = 0
    assert within(ix.s1, ix.s1_conf, truth)
    assert within(ix.st, ix.st_conf, truth)
    assert np.all(np.abs(ix.s2[np.triu_indices(6, 1)]) <= ix.s2_conf[np.triu_indices(6, 1)] + 1e-9)


def test_unlabelled_rows_drop_their_base_sample():
    design = sobol_design(64, seed=2)
    y = unit(design.values) @ np.arange(1.0, 7.0)
    holed = y.copy()
    holed[[3, 14 * 10 + 5, 14 * 10 + 6]] = np.nan  # base samples 0 and 10
    ix = analyze(design, holed, seed=1)
    assert ix.dropped == (0, 10) and ix.n == 62
    keep = np.delete(y.reshape(64, 14), [0, 10], axis=0).ravel()
    reference = analyze(Design(n=62, seed=2, values=np.zeros((len(keep), 6))), keep, seed=1)
    np.testing.assert_allclose(ix.s1, reference.s1)
    np.testing.assert_allclose(ix.st, reference.st)


@pytest.mark.parametrize("value, word", [(1.0, "succeeded"), (0.0, "failed")])
def test_constant_outcomes_are_an_error(value, word):
    design = sobol_design(8, seed=0)
    with pytest.raises(SensitivityError, match=f"all 112 labelled trials {word}"):
        analyze(design, np.full(len(design), value))


def test_bad_inputs():
    design = sobol_design(8, seed=0)
    with pytest.raises(SensitivityError, match="111 outcomes for a design of 112 rows"):
        analyze(design, np.zeros(111))
    y = np.random.default_rng(0).integers(0, 2, len(design)).astype(float)
    y[::14] = np.nan
    with pytest.raises(SensitivityError, match="only 0 of 8 base samples"):
        analyze(design, y)


def test_binary_outcomes_seeded():
    design = sobol_design(32, seed=4)
    y = (np.random.default_rng(1).random(len(design)) < 0.3).astype(float)
    a, b = analyze(design, y, seed=0), analyze(design, y, seed=0)
    np.testing.assert_array_equal(a.s1_conf, b.s1_conf)  # seed 0 is honoured too


def test_dict_round_trip():
    design = sobol_design(16, seed=1)
    ix = analyze(design, unit(design.values) @ np.arange(6.0), seed=1)
    back = Indices.from_dict(json.loads(ix.to_json()))
    np.testing.assert_allclose(back.s2, ix.s2)
    np.testing.assert_allclose(back.st_conf, ix.st_conf)
    with pytest.raises(ValueError, match="S1 lacks force"):
        Indices.from_dict({**ix.to_dict(), "S1": {k: 0.1 for k in ("theta", "alpha", "beta", "height", "mode")}})


def success_probability(values):
    """Synthetic grasp: success driven by height and theta only (about 16% success)."""
    return 0.05 + 0.5 * np.exp(-(((values[:, 3] - 0.7) / 0.25) ** 2)) * (0.5 + 0.5 * np.cos(2 * values[:, 0]))


def test_surrogate_recovers_the_driving_controls():
    design = sobol_design(140, seed=3)  # the paper's 1960 trials
    y = (np.random.default_rng(0).random(len(design)) < success_probability(design.values)).astype(float)
    trials = analyze(design, y, seed=1)
    surrogate = surrogate_indices(fit_surrogate(design.values, y), n=1024, seed=1)
    truth = surrogate_indices(success_probability, n=1024, seed=1)
    assert set(np.argsort(surrogate.st)[-2:]) == {0, 3} == set(np.argsort(truth.st)[-2:])
    assert np.all(surrogate.st[[1, 2, 4, 5]] < 0.1)
    assert np.all(trials.st[[1, 2, 4, 5]] > 0.5)  # binary outcomes: the paper's Table II pattern
    rows = compare(trials, surrogate)
    assert [r["control"] for r in rows] == ["theta", "alpha", "beta", "height", "mode", "force"]
    assert rows[3]["ST_trials"] == trials.st[3] and rows[3]["ST_surrogate"] == surrogate.st[3]
    assert "S1_overlap" in rows[0]


def interacting_probability(values):
    """Synthetic grasp with a pure interaction: tilting both ways together helps, one way alone hurts (alpha x
    beta, no main effect of either), plus a main effect of height."""
    u_alpha, u_beta = values[:, 1] / np.radians(10), values[:, 2] / np.radians(30)
    return np.clip(0.3 + 0.35 * u_alpha * u_beta + 0.2 * (values[:, 3] - 0.5), 0.01, 0.99)


def test_the_pairwise_surrogate_sees_an_interaction_that_the_additive_one_cannot():
    design = sobol_design(140, seed=5)
    y = (np.random.default_rng(2).random(len(design)) < interacting_probability(design.values)).astype(float)
    truth = surrogate_indices(interacting_probability, n=2048, seed=1)
    pairwise = surrogate_indices(fit_pairwise_surrogate(design.values, y), n=2048, seed=1)
    additive = surrogate_indices(fit_surrogate(design.values, y), n=2048, seed=1)
    assert truth.s2[1, 2] > 0.5
    assert pairwise.s2[1, 2] > 0.3 and abs(additive.s2[1, 2]) < 0.05
    others = [pairwise.s2[i, j] for i in range(6) for j in range(i + 1, 6) if (i, j) != (1, 2)]
    assert max(abs(v) for v in others) < 0.05  # no interaction the data do not have


def test_the_pairwise_surrogate_stays_additive_on_additive_data():
    design = sobol_design(140, seed=3)
    y = (np.random.default_rng(0).random(len(design)) < success_probability(design.values)).astype(float)
    fitted = fit_pairwise_surrogate(design.values, y)
    indices = surrogate_indices(fitted, n=2048, seed=1)
    assert set(np.argsort(indices.st)[-2:]) == {0, 3}
    assert max(abs(indices.s2[i, j]) for i in range(6) for j in range(i + 1, 6) if (i, j) != (0, 3)) < 0.05
