import math

import numpy as np
import pytest

from cassl_learner.controls import BINS, CONTROLS, NAMES, bins_to_values, check_values, index_of, values_to_bins


def test_table_one():
    assert NAMES == ("theta", "alpha", "beta", "height", "mode", "force")
    assert BINS == (20, 10, 10, 5, 3, 20)
    theta, alpha, beta, height, mode, force = CONTROLS
    assert (theta.low, theta.high) == (-math.pi, math.pi)
    assert alpha.high == pytest.approx(math.radians(10)) and beta.low == pytest.approx(math.radians(-30))
    assert (height.low, height.high, force.low, force.high) == (0, 1, 15, 60)
    assert mode.discrete and not force.discrete


def test_bin_centres_and_back():
    all_bins = np.array([[j % n for n in BINS] for j in range(20)])
    values = bins_to_values(all_bins)
    np.testing.assert_array_equal(values_to_bins(values), all_bins)
    assert values[0, 5] == pytest.approx(15 + 2.25 / 2)  # force bin 0 centre
    assert values[3, 3] == pytest.approx(0.7)  # height bin 3 of 5
    assert values[2, 4] == 2.0  # mode is the bin itself


def test_range_edges():
    top = np.array([c.high for c in CONTROLS])
    bottom = np.array([c.low for c in CONTROLS])
    np.testing.assert_array_equal(values_to_bins(top), np.array(BINS) - 1)
    np.testing.assert_array_equal(values_to_bins(bottom), np.zeros(6))


@pytest.mark.parametrize("column, value, message", [
    (0, 4.0, "theta: value 4.0 outside"),
    (3, float("nan"), "height: value nan is not finite"),
    (5, float("inf"), "force: value inf is not finite"),
    (4, 1.5, "mode: value 1.5 is not one of the modes"),
    (1, math.radians(11), "alpha: value"),
])
def test_invalid_values(column, value, message):
    values = bins_to_values(np.zeros(6, dtype=int))
    values[column] = value
    with pytest.raises(ValueError, match=message):
        check_values(values)


def test_bad_bins_and_names():
    with pytest.raises(ValueError, match="mode: bin 3 outside 0..2"):
        bins_to_values(np.array([0, 0, 0, 0, 3, 0]))
    with pytest.raises(ValueError, match="unknown control 'gripper'"):
        index_of("gripper")
