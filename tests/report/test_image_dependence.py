import math

import numpy as np
import pytest

from cassl.report.image_dependence import (
    Choice,
    axial_correlation,
    bin_usage,
    closing_yaw,
    elongation,
    image_dependence,
    theta_follows_object,
)
from cassl_learner.controls import CONTROLS

THETA = CONTROLS[0]


def theta_bin_for_closing(yaw: float) -> int:
    """The theta bin whose closing direction is nearest `yaw` (closing yaw = pi/2 - theta)."""
    theta = (math.pi / 2 - yaw + math.pi) % (2 * math.pi) - math.pi
    return THETA.value_bin(theta)


def box_of(yaw: float, long: float = 60.0, short: float = 20.0) -> tuple[int, int]:
    """The axis-aligned box of a long x short rectangle turned by yaw."""
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    return round(long * c + short * s), round(long * s + short * c)


def test_bin_usage_counts_bins_and_the_modal_share():
    bins = np.array([[3, 0, 0, 0, 0, 0]] * 3 + [[5, 0, 0, 1, 0, 0]])
    usage = bin_usage(bins)
    assert usage["theta"] == {"bins_used": 2, "bins": 20, "modal_bin": 3, "modal_fraction": 0.75}
    assert usage["height"]["bins_used"] == 2 and usage["alpha"]["modal_fraction"] == 1.0


def test_axial_correlation_known_answers():
    rng = np.random.default_rng(0)
    a = rng.uniform(-math.pi, math.pi, 200)
    assert axial_correlation(a, a + 0.7) == pytest.approx(1.0)  # any offset
    assert axial_correlation(a, a + math.pi) == pytest.approx(1.0)  # a half turn is the same axis
    assert axial_correlation(a, -a) == pytest.approx(-1.0)
    assert abs(axial_correlation(a, rng.uniform(-math.pi, math.pi, 200))) < 0.2
    assert math.isnan(axial_correlation(a, np.full(200, 0.3)))


def test_elongation_separates_a_bar_from_a_disc():
    yaws = np.linspace(0, math.pi, 8, endpoint=False)
    assert elongation(yaws, [box_of(y) for y in yaws]) > 0.5
    assert elongation(yaws, [(40, 30)] * 8) == pytest.approx(0.0, abs=1e-9)


def synthetic(follow: bool, seed: int = 0) -> list[Choice]:
    """A bar (elongated) and a disc, 16 placements each; the policy closes across the bar if `follow`, else always
    one theta bin."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(16):
        yaw = float(rng.uniform(-math.pi, math.pi))
        theta = theta_bin_for_closing(yaw + math.pi / 2) if follow else 4
        out.append(Choice("bar", yaw, (theta, 1, 2, 3, 1, 5), box_of(yaw)))
        out.append(Choice("disc", yaw, (theta, 1, 2, 3, 1, 5), (40, 30)))
    return out


def test_theta_follows_the_object_only_when_the_policy_turns_the_hand_with_it():
    follows = theta_follows_object(synthetic(True))
    assert [row["object"] for row in follows["objects"]] == ["bar"]  # the disc is not elongated
    assert follows["mean_correlation"] > 0.8  # 18-degree bins blur it a little
    fixed = theta_follows_object(synthetic(False))
    assert fixed["objects"][0]["correlation"] is None and fixed["mean_correlation"] == 0.0
    assert fixed["objects"][0]["theta_bins_used"] == 1
    report = image_dependence(synthetic(False))
    assert report["trials"] == 32 and report["bin_usage"]["theta"]["modal_fraction"] == 1.0


def test_closing_yaw_is_a_quarter_turn_minus_theta():
    assert closing_yaw([THETA.value_bin(0.0)])[0] == pytest.approx(math.pi / 2 - THETA.bin_value(THETA.value_bin(0.0)))
