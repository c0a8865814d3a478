"""Collision boxes for detected objects (ROS-free).

A detection gives its image bounding box, H_pc and H_table but no 3-D extent, so the box is the
axis-aligned hull of where the bounding box's corner rays cross the planes z = H_table and z = H_pc
(everything the camera could have seen inside that box between the two heights), grown by `padding`.
"""

from __future__ import annotations

import numpy as np

from cassl_base.camera import Intrinsics
from cassl_planner.collision import Box
from cassl_planner.grasp import pixel_ray


def detection_box(name: str, bbox: tuple[int, int, int, int], height_pc: float, table_height: float,
                  intr: Intrinsics, camera_position: np.ndarray, camera_rotation: np.ndarray,
                  padding: float = 0.01) -> Box:
    """Box from a bbox (x_offset, y_offset, width, height) [px] and the object's heights [m]."""
    x0, y0, w, h = bbox
    top = max(height_pc, table_height + 1e-3)
    points = []
    for u in (x0, x0 + w):
        for v in (y0, y0 + h):
            ray = pixel_ray(u, v, intr, camera_rotation)
            if ray[2] >= -1e-6:
                raise ValueError("a bounding-box corner looks above the horizon")
            for z in (table_height, top):
                points.append(camera_position + ray * (z - camera_position[2]) / ray[2])
    pts = np.array(points)
    lo, hi = pts.min(0) - padding, pts.max(0) + padding
    lo[2], hi[2] = table_height, top + padding
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    return Box(name, tuple(float(v) for v in centre), tuple(float(v) for v in half))
