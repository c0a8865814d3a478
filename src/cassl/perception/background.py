"""The empty-table background: per-pixel medians of a few RGB-D frames, and the foreground of a new frame
against it (ROS-free).

Depth is the main cue: a pixel is foreground when it is closer than the background by more than
`n_sigma` times the sensor's depth noise at that range (sigma = depth_noise_k * z^2, or the spread seen
while learning, whichever is larger) and at least `min_depth_step`. Colour extends the depth evidence:
after a per-channel gain that undoes a global lighting change (fitted on background-like pixels), pixels
whose colour differs by more than `color_threshold` count only when they lie within `color_reach` px of
depth foreground, so a shadow or a lighting change alone never makes an object.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cv2
import numpy as np

GAIN_STRIDE = 4  # px: the lighting gain is fitted on every 4th row and column


@dataclass
class ForegroundConfig:
    n_sigma: float = 4.0
    depth_noise_k: float = 0.002  # m^-1: sigma = k z^2 (the Carmine's structured-light noise)
    min_depth_step: float = 0.008  # m
    color_threshold: float = 40.0  # 0-255, max over channels after gain compensation
    color_reach: int = 6  # px
    open_size: int = 3  # px, removes speckles of depth noise
    close_size: int = 5  # px, fills small holes

    def check(self) -> str:
        if self.n_sigma <= 0 or self.depth_noise_k < 0 or self.min_depth_step <= 0 or self.color_threshold <= 0 \
                or self.color_reach < 0 or self.open_size < 1 or self.close_size < 1:
            return "n_sigma, min_depth_step, color_threshold > 0; depth_noise_k, color_reach >= 0; kernel sizes >= 1"
        return ""


class BackgroundModel:
    """Learns from frames added with `add`; `foreground(rgb, depth)` once `ready`."""

    def __init__(self, frames: int = 5, config: ForegroundConfig | None = None) -> None:
        if frames < 1:
            raise ValueError("a background needs at least one frame")
        self.frames = frames
        self.config = config or ForegroundConfig()
        self._rgb: list[np.ndarray] = []
        self._depth: list[np.ndarray] = []
        self.rgb: np.ndarray | None = None  # HxWx3 float32 median
        self.depth: np.ndarray | None = None  # HxW float32 median (NaN: never a reading)
        self.depth_spread: np.ndarray | None = None
        self.depth_step: np.ndarray | None = None  # HxW: how much closer than the background is foreground [m]
        self.lit: np.ndarray | None = None  # pixels bright enough to fit a lighting gain on

    @property
    def ready(self) -> bool:
        return self.depth is not None

    def reset(self) -> None:
        """Forget the background (a moved camera, a changed table) and learn again from the next frames."""
        self._rgb, self._depth = [], []
        self.rgb = self.depth = self.depth_spread = self.depth_step = self.lit = None

    def add(self, rgb: np.ndarray, depth: np.ndarray) -> bool:
        """Add a learning frame; True once the model is complete (further frames are ignored)."""
        if self.ready:
            return True
        if self._depth and (depth.shape != self._depth[0].shape or rgb.shape[:2] != depth.shape):
            raise ValueError("background frames differ in size")
        self._rgb.append(rgb.astype(np.float32))
        self._depth.append(depth.astype(np.float32))
        if len(self._depth) >= self.frames:
            stack = np.stack(self._depth)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels stay NaN
                self.depth = np.nanmedian(stack, axis=0)
                spread = np.nanstd(stack, axis=0) if len(stack) > 2 else np.zeros_like(self.depth)
            self.depth_spread = np.nan_to_num(spread)
            c = self.config
            with np.errstate(invalid="ignore"):  # NaN where the background has no reading: never foreground
                sigma = np.maximum(c.depth_noise_k * self.depth ** 2, self.depth_spread)
                self.depth_step = np.maximum(c.n_sigma * sigma, c.min_depth_step)
            self.rgb = np.median(np.stack(self._rgb), axis=0)
            self.lit = np.minimum(np.minimum(self.rgb[..., 0], self.rgb[..., 1]), self.rgb[..., 2]) > 10
            self._rgb, self._depth = [], []
        return self.ready

    def foreground(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """Boolean HxW mask of what is new in front of the background."""
        if not self.ready:
            raise RuntimeError("background not learned yet")
        if depth.shape != self.depth.shape or rgb.shape[:2] != depth.shape:
            raise ValueError(f"frame {depth.shape} does not match the background {self.depth.shape}")
        c = self.config
        with np.errstate(invalid="ignore"):
            depth_fg = self.depth - depth > self.depth_step  # NaN compares False
        depth_fg = _open(depth_fg, c.open_size)
        frame = rgb.astype(np.float32)
        sample = (~depth_fg & self.lit)[::GAIN_STRIDE, ::GAIN_STRIDE]
        if sample.sum() > 100:
            ratio = frame[::GAIN_STRIDE, ::GAIN_STRIDE][sample] / self.rgb[::GAIN_STRIDE, ::GAIN_STRIDE][sample]
            np.divide(frame, np.maximum(np.median(ratio, axis=0), 1e-3), out=frame)
        diff = np.abs(np.subtract(frame, self.rgb, out=frame), out=frame)
        color_fg = np.maximum(np.maximum(diff[..., 0], diff[..., 1]), diff[..., 2]) > c.color_threshold
        if c.color_reach > 0:
            near = cv2.dilate(depth_fg.astype(np.uint8), _kernel(2 * c.color_reach + 1)).astype(bool)
            mask = depth_fg | (color_fg & near)
        else:
            mask = depth_fg
        return cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, _kernel(c.close_size)).astype(bool)


def _kernel(size: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


def _open(mask: np.ndarray, size: int) -> np.ndarray:
    return cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, _kernel(size)).astype(bool)
