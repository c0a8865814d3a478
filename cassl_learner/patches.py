"""Patch geometry shared by training and inference: square patches centred inside an object's box.

A patch centred at pixel (x, y) has side s = patch_scale * max(box w, box h) (or a fixed side in pixels, which
keeps the object's apparent size in the patch) and covers the pixels
x - s//2 .. x - s//2 + s - 1 (likewise in y); pixels outside the image repeat the border. It is
resized to the network's input size.
"""
from __future__ import annotations

import cv2
import numpy as np

Box = tuple[int, int, int, int]  # x, y, width, height [px]


def patch_side(box: Box, patch_scale: float, fixed: int = 0) -> int:
    """Side of the patches for an object box: `fixed` pixels when given, else patch_scale times its larger side."""
    if box[2] <= 0 or box[3] <= 0:
        raise ValueError(f"box {box} has no area")
    return fixed if fixed > 0 else max(2, round(patch_scale * max(box[2], box[3])))


def sample_centres(box: Box, n: int, rng: np.random.Generator) -> np.ndarray:
    """n integer pixel centres uniformly inside the box, (n, 2) as x, y."""
    x, y, w, h = box
    if w <= 0 or h <= 0:
        raise ValueError(f"box {box} has no area")
    return np.stack([x + rng.integers(0, w, n), y + rng.integers(0, h, n)], axis=1)


def box_centre(box: Box) -> np.ndarray:
    """The box's centre pixel, (1, 2) as x, y."""
    x, y, w, h = box
    if w <= 0 or h <= 0:
        raise ValueError(f"box {box} has no area")
    return np.array([[x + w // 2, y + h // 2]])


def extract_patch(image: np.ndarray, centre: tuple[float, float], side: int, size: int) -> np.ndarray:
    """The side x side patch of an HxWx3 uint8 image at centre (x, y), resized to size x size."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"expected an HxWx3 uint8 image, got {image.shape} {image.dtype}")
    # getRectSubPix starts at centre - (side - 1) / 2 and replicates the border outside the image.
    shift = (side - 1) / 2 - side // 2
    patch = cv2.getRectSubPix(image, (side, side), (float(centre[0]) + shift, float(centre[1]) + shift))
    interpolation = cv2.INTER_AREA if side > size else cv2.INTER_LINEAR
    return cv2.resize(patch, (size, size), interpolation=interpolation)


def extract_patches(image: np.ndarray, centres: np.ndarray, side: int, size: int) -> np.ndarray:
    """Patches at every centre, (n, size, size, 3) uint8."""
    return np.stack([extract_patch(image, (cx, cy), side, size) for cx, cy in centres])
