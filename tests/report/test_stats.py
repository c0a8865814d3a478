"""Wilson intervals against known values (scipy's binomtest gives the same score interval)."""

import numpy as np
import pytest
from scipy.stats import binomtest

from cassl.report.stats import (
    mcnemar_exact,
    mean_interval,
    paired_difference,
    paired_equivalence,
    rate_with_interval,
    wilson_interval,
)


@pytest.mark.parametrize("k,n", [(0, 10), (3, 10), (10, 10), (40, 300), (150, 300), (1, 1000)])
def test_wilson_matches_scipy(k, n):
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-6)


def test_rate_with_interval_and_bad_input():
    out = rate_with_interval(40, 300)
    assert out["rate"] == pytest.approx(0.1333, abs=1e-4) and out["ci95"][0] < 0.1333 < out["ci95"][1]
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(5, 3)


def test_mcnemar_is_the_exact_binomial_test_of_the_discordant_pairs():
    assert mcnemar_exact(93, 55) == pytest.approx(binomtest(93, 148, 0.5).pvalue)
    assert mcnemar_exact(93, 55) == pytest.approx(0.0023, abs=2e-4)  # the evaluation-power note's 0.002
    assert mcnemar_exact(0, 0) == 1.0 and mcnemar_exact(5, 5) == pytest.approx(1.0)


def test_paired_difference_counts_discordant_pairs_and_brackets_the_difference():
    a = [1] * 30 + [0] * 10 + [1] * 20 + [0] * 40  # 50 of 100
    b = [1] * 30 + [1] * 10 + [0] * 20 + [0] * 40  # 40 of 100
    out = paired_difference(a, b, resamples=4000)
    assert out["difference"] == pytest.approx(0.10) and (out["a_only"], out["b_only"]) == (20, 10)
    assert out["ci95"][0] < 0.10 < out["ci95"][1]
    # the bootstrap's half-width is that of the paired differences' mean: sd(d) / sqrt(n) * 1.96
    d = np.array(a) - np.array(b)
    half = 1.96 * d.std() / np.sqrt(len(d))
    assert (out["ci95"][1] - out["ci95"][0]) / 2 == pytest.approx(half, rel=0.1)
    assert out["mcnemar_p"] == pytest.approx(binomtest(20, 30).pvalue)
    with pytest.raises(ValueError):
        paired_difference([1, 0], [1])


def test_strata_pool_their_discordant_pairs_and_average_their_differences():
    a = [[1, 1, 0, 0], [1, 0, 0, 0]]
    b = [[0, 1, 0, 0], [0, 0, 1, 0]]
    out = paired_difference(a, b, resamples=100)
    assert (out["a_only"], out["b_only"], out["pairs"]) == (2, 1, 8) and out["difference"] == pytest.approx(1 / 8)


def test_mean_interval_is_students_t():
    out = mean_interval([0.4, 0.5, 0.6])
    assert out["mean"] == pytest.approx(0.5) and out["ci95"] == pytest.approx([0.5 - 0.2484, 0.5 + 0.2484], abs=1e-3)
    assert mean_interval([0.5])["ci95"] is None


def test_mean_interval_is_clipped_to_the_range_of_the_quantity():
    assert mean_interval([0.9, 1.0])["ci95"] == pytest.approx([0.315, 1.0], abs=1e-3)  # t alone: [0.315, 1.585]
    assert mean_interval([0.0, 0.1])["ci95"] == pytest.approx([0.0, 0.685], abs=1e-3)
    assert mean_interval([-0.9, -1.0], (-1.0, 1.0))["ci95"] == pytest.approx([-1.0, -0.315], abs=1e-3)


def test_paired_equivalence_shows_the_same_rate_only_with_enough_pairs():
    # 30% discordant and balanced: 2,000 pairs show equivalence within 3 points, 300 cannot
    assert paired_equivalence(300, 300, 2000, 0.03)["equivalent"]
    small = paired_equivalence(45, 45, 300, 0.03)
    assert not small["equivalent"] and small["difference"] == 0
    # a real 5-point difference is not equivalent within 3, however many pairs
    big = paired_equivalence(350, 250, 2000, 0.03)
    assert big["difference"] == 0.05 and not big["equivalent"] and big["p_upper"] > 0.5
    assert paired_equivalence(2, 1, 2000, 0.03) == {"difference": 0.0005, "margin": 0.03, "pairs": 2000,
                                                    "a_only": 2, "b_only": 1, "p_lower": 0.0, "p_upper": 0.0,
                                                    "equivalent": True}  # 3 discordant pairs cannot move 3 points
    with pytest.raises(ValueError, match="need 0 <= discordant"):
        paired_equivalence(5, 5, 8, 0.03)
