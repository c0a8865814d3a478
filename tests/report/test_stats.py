"""Wilson intervals against known values (scipy's binomtest gives the same score interval)."""

import pytest
from scipy.stats import binomtest

from cassl.report.stats import rate_with_interval, wilson_interval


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
