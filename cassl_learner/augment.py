"""Rotation augmentation for the grasp angle: a patch turned by k theta bins, its theta label shifted with it.

theta turns the hand about its approach axis; with a vertical approach the closing direction's yaw in base_link is
pi/2 - theta (cassl_base.grasp_pose). The head camera looks forward and down, so turning the image counter-clockwise
(as displayed) by phi is, to a first approximation, turning the object by +phi about the vertical, after which the
grasp that worked needs theta - phi: a patch turned by k bins' width (18 degrees) takes theta bin - k (mod 20).
alpha and beta tilt the approach about base_link's own axes, so they do not turn with the object: a turned example
teaches nothing about them and its alpha and beta losses are masked out. The view is oblique, not top-down, so the
turn is only approximately the object's; the ablation measures whether it helps.
"""
from __future__ import annotations

import cv2
import numpy as np

from .controls import BINS, index_of

THETA, ALPHA, BETA = index_of("theta"), index_of("alpha"), index_of("beta")
THETA_BINS = BINS[THETA]


def rotate_theta(images: np.ndarray, bins: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Each of the uint8 patches (N, S, S, 3) turned by a random whole number k of theta bins (k = 0 included),
    counter-clockwise, the border replicated; returns the patches, the bins (N, 6) with theta shifted by -k and a
    loss mask (N, 6) float32 that is 0 for alpha and beta of every turned example."""
    n, side = len(images), images.shape[1]
    k = rng.integers(THETA_BINS, size=n)
    out = np.empty_like(images)
    centre = ((side - 1) / 2, (side - 1) / 2)
    for i in range(n):
        if k[i] == 0:
            out[i] = images[i]
            continue
        m = cv2.getRotationMatrix2D(centre, float(k[i]) * 360.0 / THETA_BINS, 1.0)
        out[i] = cv2.warpAffine(images[i], m, (side, side), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    shifted = bins.copy()
    shifted[:, THETA] = (bins[:, THETA] - k) % THETA_BINS
    mask = np.ones(bins.shape, dtype=np.float32)
    mask[k != 0, ALPHA] = 0.0
    mask[k != 0, BETA] = 0.0
    return out, shifted, mask
