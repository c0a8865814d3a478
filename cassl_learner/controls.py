"""The six grasp controls of the paper's Table I: ranges, bins and bin <-> value mapping.

Order everywhere: theta, alpha, beta, height, mode, force. Angles are in radians.
A continuous control's bin j covers [low + j*w, low + (j+1)*w) with w = (high - low) / bins and maps
back to its centre; mode is discrete and its bin is the mode itself (0 pinch, 1 basic, 2 wide).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Control:
    """One control dimension: name, inclusive range, number of bins, and whether it is discrete."""

    name: str
    low: float
    high: float
    bins: int
    discrete: bool = False

    @property
    def width(self) -> float:
        """Width of one bin (1 for the discrete mode)."""
        return 1.0 if self.discrete else (self.high - self.low) / self.bins

    def bin_value(self, bin_index: int) -> float:
        """Continuous value of a bin: its centre, or the mode itself."""
        if not 0 <= bin_index < self.bins:
            raise ValueError(f"{self.name}: bin {bin_index} outside 0..{self.bins - 1}")
        if self.discrete:
            return float(bin_index)
        return self.low + (bin_index + 0.5) * self.width

    def value_bin(self, value: float) -> int:
        """Bin holding a continuous value (the top of the range falls in the last bin)."""
        self.check(value)
        if self.discrete:
            return int(value)
        return min(int((value - self.low) / self.width), self.bins - 1)

    def check(self, value: float) -> None:
        """Raise ValueError unless value is finite, in range, and integral for a discrete control."""
        if not math.isfinite(value):
            raise ValueError(f"{self.name}: value {value} is not finite")
        if not self.low - 1e-9 <= value <= self.high + 1e-9:
            raise ValueError(f"{self.name}: value {value} outside [{self.low}, {self.high}]")
        if self.discrete and value != int(value):
            raise ValueError(f"{self.name}: value {value} is not one of the modes 0..{self.bins - 1}")


CONTROLS: tuple[Control, ...] = (
    Control("theta", -math.pi, math.pi, 20),
    Control("alpha", math.radians(-10.0), math.radians(10.0), 10),
    Control("beta", math.radians(-30.0), math.radians(30.0), 10),
    Control("height", 0.0, 1.0, 5),
    Control("mode", 0.0, 2.0, 3, discrete=True),
    Control("force", 15.0, 60.0, 20),
)
NAMES: tuple[str, ...] = tuple(c.name for c in CONTROLS)
BINS: tuple[int, ...] = tuple(c.bins for c in CONTROLS)
K = len(CONTROLS)


def message_fields(values) -> dict[str, float | int]:
    """GraspControls' fields of control values, by name (mode as an integer)."""
    return {c.name: int(round(float(v))) if c.discrete else float(v) for c, v in zip(CONTROLS, values)}


def values_of(message) -> np.ndarray:
    """Control values of a GraspControls message (rclpy's or rosbags'), in control order."""
    return np.array([float(getattr(message, name)) for name in NAMES])


def index_of(name: str) -> int:
    """Position of a control by name, with a clear error for unknown names."""
    try:
        return NAMES.index(name)
    except ValueError:
        raise ValueError(f"unknown control {name!r}; controls are {', '.join(NAMES)}") from None


def bins_to_values(bins: np.ndarray) -> np.ndarray:
    """Map bins (..., 6) to continuous values (..., 6)."""
    bins = np.asarray(bins)
    flat = bins.reshape(-1, K)
    out = np.array([[c.bin_value(int(b)) for c, b in zip(CONTROLS, row)] for row in flat], dtype=float)
    return out.reshape(bins.shape)


def values_to_bins(values: np.ndarray) -> np.ndarray:
    """Map continuous values (..., 6) to bins (..., 6), validating every value."""
    values = np.asarray(values, dtype=float)
    flat = values.reshape(-1, K)
    out = np.array([[c.value_bin(float(v)) for c, v in zip(CONTROLS, row)] for row in flat], dtype=np.int64)
    return out.reshape(values.shape)


def check_values(values: np.ndarray) -> None:
    """Validate continuous values (..., 6): finite, in range, integral mode."""
    values = np.asarray(values, dtype=float)
    if values.shape[-1:] != (K,):
        raise ValueError(f"expected {K} controls in the last axis, got shape {values.shape}")
    for row in values.reshape(-1, K):
        for c, v in zip(CONTROLS, row):
            c.check(float(v))
