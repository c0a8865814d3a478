"""Deterministic RGB-D test frames: frame i can be regenerated from i alone, so a recording can be checked."""

from __future__ import annotations

import numpy as np

WIDTH, HEIGHT = 640, 480


def pattern_frame(index: int, width: int = WIDTH, height: int = HEIGHT) -> tuple[np.ndarray, np.ndarray]:
    """Return (rgb uint8 HxWx3, depth float32 HxW in metres) for frame `index`."""
    ys, xs = np.mgrid[0:height, 0:width]
    rgb = np.empty((height, width, 3), np.uint8)
    rgb[..., 0] = (xs + 3 * index) % 256
    rgb[..., 1] = (ys + 5 * index) % 256
    rgb[..., 2] = (xs // 16 + ys // 16 + index) % 256
    depth = (0.5 + 0.001 * ((xs + ys + index) % 1000)).astype(np.float32)
    return rgb, depth


def camera_matrix(width: int = WIDTH, height: int = HEIGHT, hfov_deg: float = 58.0) -> np.ndarray:
    """Pinhole intrinsics K for a camera of the given size and horizontal field of view."""
    f = 0.5 * width / np.tan(np.radians(hfov_deg) / 2)
    return np.array([[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])
