"""The Fetch head camera's model (a PrimeSense Carmine 1.09): image size and pinhole intrinsics, and the
pinhole back-projection into base_link (`Camera`) (ROS-free).

Pinhole, 640x480, fx = fy = 570.34 px (58.6 x 45.6 deg FOV), principal point at the image centre
(319.5, 239.5) in pixel-index coordinates, no distortion (the OpenNI defaults; a real camera's
camera_info overrides them). The sim renders with these (cassl_sim.camera); the planner and the
orchestrator project and unproject with them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WIDTH, HEIGHT = 640, 480
FOCAL = 570.3422  # px, the OpenNI default for the Carmine/Kinect family


@dataclass(frozen=True)
class Intrinsics:
    width: int = WIDTH
    height: int = HEIGHT
    fx: float = FOCAL
    fy: float = FOCAL
    cx: float = (WIDTH - 1) / 2
    cy: float = (HEIGHT - 1) / 2

    def k(self) -> np.ndarray:
        """The 3x3 camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, p_optical: np.ndarray) -> np.ndarray:
        """Pixel (u, v) of 3-D points (..., 3) in the optical frame (z forward, x right, y down)."""
        p = np.asarray(p_optical, dtype=float)
        return np.stack([self.fx * p[..., 0] / p[..., 2] + self.cx, self.fy * p[..., 1] / p[..., 2] + self.cy], -1)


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
