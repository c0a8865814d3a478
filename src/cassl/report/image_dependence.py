"""Whether a policy looks at the image: how its greedy choices spread over the bins, and whether theta follows the
object's orientation (ROS-free; from evaluation trials).

- Bin usage, per control: how many bins were chosen over the placements and how often the most frequent one was.
  A policy that ignores the image chooses one bin per control whatever the object.
- Theta against the object: the closing direction's yaw, pi/2 - theta (cassl_base.grasp_pose), against the object's
  placed yaw, per object. Footprints and the closing line are symmetric under a half turn, so both angles are
  axial: the correlation is Jammalamadaka and SenGupta's circular coefficient of the doubled angles, which no
  object-specific offset (a mesh's own yaw 0) changes; 1 when the hand turns with the object.
- Elongated objects: where the object's image box changes shape as it turns, as only an elongated footprint's does.
  The elongation is the amplitude a of log(w / h) = c + a cos(2 yaw - phase), fitted by least squares over the
  object's placements; objects with a >= ELONGATED (the box's aspect ratio swinging by a factor e^(2a) >= 1.5)
  and at least MIN_PLACEMENTS placements are scored.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cassl_learner.controls import BINS, CONTROLS, NAMES, index_of

ELONGATED = 0.2
MIN_PLACEMENTS = 8
THETA = index_of("theta")


@dataclass(frozen=True)
class Choice:
    """One evaluation trial as this analysis needs it: the object, its placed yaw [rad], the chosen bins (6,) and
    the detection box's width and height [px]."""

    object_id: str
    yaw: float
    bins: tuple[int, ...]
    box_size: tuple[int, int]


def bin_usage(bins: np.ndarray) -> dict[str, dict]:
    """Per control: bins used (of how many), the modal bin and the fraction of choices that took it."""
    bins = np.asarray(bins, dtype=np.int64).reshape(-1, len(NAMES))
    if len(bins) == 0:
        raise ValueError("no choices to count")
    usage = {}
    for i, (control, n) in enumerate(zip(CONTROLS, BINS)):
        counts = np.bincount(bins[:, i], minlength=n)
        usage[control.name] = {"bins_used": int((counts > 0).sum()), "bins": n, "modal_bin": int(counts.argmax()),
                               "modal_fraction": round(float(counts.max() / len(bins)), 4)}
    return usage


def axial_correlation(a: Sequence[float], b: Sequence[float]) -> float:
    """Jammalamadaka-SenGupta circular correlation of the doubled angles 2a and 2b (radians); NaN when either
    doubled angle does not vary."""
    x, y = 2.0 * np.asarray(a, dtype=float), 2.0 * np.asarray(b, dtype=float)
    if x.shape != y.shape or len(x) < 2:
        raise ValueError(f"need two equal-length angle lists of at least 2, got {x.shape} and {y.shape}")
    sx = np.sin(x - math.atan2(np.sin(x).sum(), np.cos(x).sum()))
    sy = np.sin(y - math.atan2(np.sin(y).sum(), np.cos(y).sum()))
    denominator = math.sqrt(float((sx * sx).sum() * (sy * sy).sum()))
    return float((sx * sy).sum() / denominator) if denominator > 1e-9 else math.nan


def elongation(yaws: Sequence[float], box_sizes: Sequence[tuple[int, int]]) -> float:
    """Amplitude of log(w / h) over cos and sin of 2 yaw (least squares): 0 for a box that keeps its shape."""
    yaw = np.asarray(yaws, dtype=float)
    size = np.asarray(box_sizes, dtype=float)
    if len(yaw) < 3 or size.shape != (len(yaw), 2) or (size <= 0).any():
        raise ValueError("need at least 3 placements with positive box sizes")
    design = np.stack([np.ones_like(yaw), np.cos(2 * yaw), np.sin(2 * yaw)], axis=1)
    coef, *_ = np.linalg.lstsq(design, np.log(size[:, 0] / size[:, 1]), rcond=None)
    return float(math.hypot(coef[1], coef[2]))


def closing_yaw(theta_bins: np.ndarray) -> np.ndarray:
    """Yaw [rad] of the closing direction of a vertical grasp at each theta bin's centre: pi/2 - theta."""
    return np.array([math.pi / 2 - CONTROLS[THETA].bin_value(int(b)) for b in theta_bins])


def theta_follows_object(choices: Sequence[Choice]) -> dict:
    """Per elongated object: its elongation, the theta bins it got and the axial correlation of the closing
    direction with its yaw; and their mean (NaN correlations, a theta that never changed, count as 0)."""
    by_object: dict[str, list[Choice]] = {}
    for c in choices:
        by_object.setdefault(c.object_id, []).append(c)
    rows = []
    for object_id, cs in sorted(by_object.items()):
        if len(cs) < MIN_PLACEMENTS:
            continue
        e = elongation([c.yaw for c in cs], [c.box_size for c in cs])
        if e < ELONGATED:
            continue
        theta = np.array([c.bins[THETA] for c in cs])
        r = axial_correlation(closing_yaw(theta), [c.yaw for c in cs])
        rows.append({"object": object_id, "placements": len(cs), "elongation": round(e, 3),
                     "theta_bins_used": int(len(set(theta.tolist()))),
                     "correlation": None if math.isnan(r) else round(r, 3)})
    values = [row["correlation"] or 0.0 for row in rows]
    return {"objects": rows, "mean_correlation": round(float(np.mean(values)), 3) if rows else None,
            "elongated": len(rows), "min_elongation": ELONGATED}


def image_dependence(choices: Sequence[Choice]) -> dict:
    """Bin usage over all choices and theta against the object on the elongated ones."""
    return {"trials": len(choices), "bin_usage": bin_usage(np.array([c.bins for c in choices])),
            "theta": theta_follows_object(choices)}
