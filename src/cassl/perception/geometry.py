"""Pinhole back-projection from the head camera into base_link (ROS-free)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Camera:
    """Intrinsics (px) and the optical frame's pose in base_link (position, 3x3 rotation; z forward, x right,
    y down)."""

    fx: float
    fy: float
    cx: float
    cy: float
    position: np.ndarray
    rotation: np.ndarray

    def points(self, us: np.ndarray, vs: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """base_link points (N x 3) of pixels (us, vs) with z-depths [m]."""
        optical = np.stack([(us - self.cx) / self.fx * depth, (vs - self.cy) / self.fy * depth, depth], axis=-1)
        return optical @ self.rotation.T + self.position

    def cloud(self, depth: np.ndarray) -> np.ndarray:
        """HxWx3 base_link points of a depth image (NaN where the depth is)."""
        vs, us = np.indices(depth.shape, dtype=np.float64)
        return self.points(us, vs, depth.astype(np.float64))
