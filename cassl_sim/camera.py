"""The simulated head camera: rendering and depth noise of the camera model in cassl_base.camera (ROS-free).

Depth is registered to the RGB frame (one render), z-depth along the optical axis in metres, float32;
pixels outside the sensor's range 0.35-3.5 m are NaN (REP 118). Noise: z + N(0, (DEPTH_NOISE_K * z^2)^2),
rounded to 1 mm (structured-light disparity noise grows with the square of range; ~2 mm at 1 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cassl_base.camera import Intrinsics

NEAR, FAR = 0.05, 5.0  # render clip planes [m]
MIN_RANGE, MAX_RANGE = 0.35, 3.5  # sensor range [m]
DEPTH_NOISE_K = 0.002  # sigma = K * z^2 [m]
DEPTH_QUANTUM = 0.001  # m


def depth_sigma(z: np.ndarray | float) -> np.ndarray | float:
    """Standard deviation [m] of the depth noise at range z [m]."""
    return DEPTH_NOISE_K * np.asarray(z) ** 2


def add_depth_noise(depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Apply the range-dependent noise, quantisation and range limits to a clean z-depth image."""
    noisy = depth + rng.standard_normal(depth.shape) * depth_sigma(depth)
    noisy = np.round(noisy / DEPTH_QUANTUM) * DEPTH_QUANTUM
    noisy[(depth < MIN_RANGE) | (depth > MAX_RANGE)] = np.nan
    return noisy.astype(np.float32)


def view_matrix(position: np.ndarray, rotation: np.ndarray) -> list[float]:
    """OpenGL view matrix (column-major, as pybullet wants) for an optical frame at a pose in the world.

    rotation: 3x3 matrix whose columns are the optical frame's x (right), y (down), z (forward) axes.
    """
    gl_from_optical = np.diag([1.0, -1.0, -1.0])  # OpenGL camera: x right, y up, looking along -z
    r_world_gl = rotation @ gl_from_optical
    view = np.eye(4)
    view[:3, :3] = r_world_gl.T
    view[:3, 3] = -r_world_gl.T @ np.asarray(position, dtype=float)
    return view.T.flatten().tolist()


def projection_matrix(intr: Intrinsics) -> list[float]:
    """OpenGL projection matrix (column-major) matching the intrinsics, principal point centred."""
    fovy = 2 * math.degrees(math.atan(intr.height / 2 / intr.fy))
    f = 1.0 / math.tan(math.radians(fovy) / 2)
    aspect = intr.width / intr.height
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2], m[2, 3] = (FAR + NEAR) / (NEAR - FAR), 2 * FAR * NEAR / (NEAR - FAR)
    m[3, 2] = -1.0
    return m.T.flatten().tolist()


def zbuffer_to_depth(zbuf: np.ndarray) -> np.ndarray:
    """Linear z-depth [m] from pybullet's non-linear depth buffer."""
    return FAR * NEAR / (FAR - (FAR - NEAR) * zbuf)


@dataclass
class Frame:
    """One RGB-D frame: rgb HxWx3 uint8, depth HxW float32 [m] (NaN: no reading), seg HxW int32 (tests only)."""

    rgb: np.ndarray
    depth: np.ndarray
    seg: np.ndarray | None = None


def render_clean(pb, position: np.ndarray, rotation: np.ndarray, intr: Intrinsics, renderer: int,
                 with_segmentation: bool = False) -> Frame:
    """Render from an optical-frame pose: RGB and clean z-depth (float64, no noise, no range limits)."""
    flags = 0 if with_segmentation else pb.ER_NO_SEGMENTATION_MASK
    _, _, rgba, zbuf, seg = pb.getCameraImage(intr.width, intr.height, view_matrix(position, rotation),
                                              projection_matrix(intr), renderer=renderer, flags=flags)
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(intr.height, intr.width, 4)[:, :, :3].copy()
    depth = zbuffer_to_depth(np.asarray(zbuf, dtype=np.float64).reshape(intr.height, intr.width))
    mask = np.asarray(seg, dtype=np.int32).reshape(intr.height, intr.width) if with_segmentation else None
    return Frame(rgb, depth, mask)


def with_noise(clean: Frame, rng: np.random.Generator | None) -> Frame:
    """The sensor's frame from a clean render: depth noise and range limits from `rng`, or clean float32 depth
    when `rng` is None."""
    depth = add_depth_noise(clean.depth, rng) if rng is not None else clean.depth.astype(np.float32)
    return Frame(clean.rgb, depth, clean.seg)
