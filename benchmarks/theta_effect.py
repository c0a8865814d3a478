"""Does theta relative to the object decide a grasp in the batch? Printed as JSON.

    python benchmarks/theta_effect.py BAGS... [--phase 0]

For each labelled trial: the object's silhouette in the recorded crop (pixels that differ from the crop border's
median colour, inside the detection box), its long axis and elongation (square root of the second moments'
eigenvalue ratio) in the image, and the hand's closing direction at the patch projected into the image with the
head camera's model (theta only: alpha and beta tilt it a little). Trials are grouped by elongation and by the
angle between the closing direction and the long axis (0: closing along the long axis, 90: across it); each
group's success rate has its Wilson interval, and within each elongation class a Fisher test compares closing
across (60-90 degrees) with along (0-30). If theta relative to the object matters, elongated objects should be
grasped more often across their long axis.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.stats import fisher_exact

from cassl.bag.trials import load_trials
from cassl.report.stats import rate_with_interval
from cassl_base.camera import Intrinsics
from cassl_base.description import camera_pose
from cassl_base.grasp_pose import grasp_rotation

FOREGROUND = 60  # summed |RGB - border median| above which a pixel is the object's
TABLE_Z = 0.75  # m: the plane the patch centre is unprojected onto (the closing direction's place in the image)
ELONGATION_CLASSES = ((1.0, 1.3), (1.3, 1.8), (1.8, math.inf))
ANGLE_CLASSES = ((0, 30), (30, 60), (60, 90))


def silhouette_axis(crop: np.ndarray, box_in_crop: tuple[int, int, int, int]) -> tuple[float, float] | None:
    """(long-axis angle counter-clockwise in the image [rad], elongation) of the object in a crop, or None."""
    pixels = crop.astype(float)
    border = np.concatenate([pixels[0], pixels[-1], pixels[:, 0], pixels[:, -1]])
    mask = np.abs(pixels - np.median(border, axis=0)).sum(axis=2) > FOREGROUND
    x0, y0, w, h = box_in_crop
    inside = np.zeros_like(mask)
    inside[y0:y0 + h, x0:x0 + w] = True
    ys, xs = np.nonzero(mask & inside)
    if len(xs) < 30:
        return None
    x, y = xs - xs.mean(), -(ys - ys.mean())
    cxx, cyy, cxy = (x * x).mean(), (y * y).mean(), (x * y).mean()
    small, large = np.linalg.eigvalsh([[cxx, cxy], [cxy, cyy]])
    return 0.5 * math.atan2(2 * cxy, cxx - cyy), math.sqrt(large / max(small, 1e-6))


def closing_angle_in_image(theta: float, patch: tuple[int, int]) -> float:
    """Image angle (counter-clockwise) of the closing direction of a vertical grasp at theta, at the patch."""
    position, rotation = camera_pose()
    camera = Intrinsics()
    ray = rotation @ np.array([(patch[0] - camera.cx) / camera.fx, (patch[1] - camera.cy) / camera.fy, 1.0])
    point = position + (TABLE_Z - position[2]) / ray[2] * ray
    closing = grasp_rotation(theta, 0.0, 0.0)[:, 1]
    (u0, v0), (u1, v1) = camera.project((np.stack([point - 0.03 * closing, point + 0.03 * closing]) - position)
                                        @ rotation)
    return math.atan2(-(v1 - v0), u1 - u0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", type=Path, nargs="+")
    parser.add_argument("--phase", type=int, default=0, help="GraspTrial phase of the trials (default 0, the batch; "
                        "3: an evaluation, whose greedy controls hardly change while the objects turn)")
    args = parser.parse_args()
    rows = []
    for r in load_trials(args.bags):
        if not r.labelled or r.phase != args.phase:
            continue
        box = (r.bbox[0] - r.crop_roi[0], r.bbox[1] - r.crop_roi[1], r.bbox[2], r.bbox[3])
        found = silhouette_axis(r.crop, box)
        if found is None:
            continue
        axis, elongation = found
        closing = closing_angle_in_image(float(r.values[0]), r.patch)
        gap = abs((closing - axis + math.pi / 2) % math.pi - math.pi / 2)
        rows.append((elongation, math.degrees(gap), int(r.success)))
    data = np.array(rows)
    out = {"phase": args.phase, "trials": len(data), "classes": []}
    for lo, hi in ELONGATION_CLASSES:
        group = data[(data[:, 0] >= lo) & (data[:, 0] < hi)]
        entry = {"elongation": [lo, None if math.isinf(hi) else hi], **rate_with_interval(int(group[:, 2].sum()),
                                                                                            len(group)), "by_angle": []}
        cells = {}
        for a, b in ANGLE_CLASSES:
            cell = group[(group[:, 1] >= a) & ((group[:, 1] < b) if b < 90 else (group[:, 1] <= b))]
            cells[(a, b)] = cell
            entry["by_angle"].append({"closing_vs_long_axis_deg": [a, b],
                                      **rate_with_interval(int(cell[:, 2].sum()), len(cell))})
        across, along = cells[(60, 90)], cells[(0, 30)]
        table = [[int(across[:, 2].sum()), len(across) - int(across[:, 2].sum())],
                 [int(along[:, 2].sum()), len(along) - int(along[:, 2].sum())]]
        entry["across_vs_along_fisher_p"] = round(float(fisher_exact(table)[1]), 4)
        out["classes"].append(entry)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
