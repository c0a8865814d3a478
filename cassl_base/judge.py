"""The grasp judge from what a real robot senses, no simulator (ROS-free).

After the lift and hold a grasp succeeded when both:
- the hand holds something: at least `min_fingers` fingers report they stopped on an object while closing
  (a Robotiq 3-finger hand's per-finger object detection; fingers that closed on nothing reach their
  commanded position), and
- the object left its place on the table: of the pixels its mask covered before the grasp, at least
  `moved_share` now read a depth other than the object's (the table shows again, or the lifted object or
  hand is in front of it). An object that stayed, with a fingertip still rubbing on it, keeps its depth.
The depth change counted is the perception's foreground rule (cassl.perception.background): more than
`n_sigma` sensor noise sigmas at that range (sigma = `depth_noise_k` z^2), and at least `min_depth_step`.
Where the perception's own mask is not at hand (the orchestrator gets a detection's box), `object_mask`
takes the box's pixels standing `min_depth_step` above the table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cassl_base.camera import Camera


@dataclass(frozen=True)
class JudgeConfig:
    min_fingers: int = 1
    moved_share: float = 0.5
    n_sigma: float = 4.0
    depth_noise_k: float = 0.002  # m^-1
    min_depth_step: float = 0.008  # m

    def check(self) -> str:
        if self.min_fingers < 1 or not 0 < self.moved_share <= 1 or self.n_sigma <= 0 or self.depth_noise_k < 0 \
                or self.min_depth_step <= 0:
            return "min_fingers >= 1, 0 < moved_share <= 1, n_sigma > 0, depth_noise_k >= 0, min_depth_step > 0"
        return ""


@dataclass(frozen=True)
class Verdict:
    success: bool
    fingers: int  # fingers stopped on something
    moved: float  # share of the object's pixels whose depth changed (NaN: no valid reading on them)

    @property
    def detail(self) -> str:
        if self.fingers == 0:
            return "no finger stopped on anything after the lift"
        return f"{self.fingers} finger(s) on something, {100 * self.moved:.0f}% of the object's pixels changed"


def object_mask(depth: np.ndarray, bbox: tuple[int, int, int, int], camera: Camera, table_height: float,
                config: JudgeConfig = JudgeConfig()) -> np.ndarray:
    """The object's pixels in a depth image: inside the box (x, y, width, height [px]), their point more than
    `min_depth_step` above the table plane (base_link z)."""
    x, y, w, h = bbox
    mask = np.zeros(depth.shape, bool)
    vs, us = np.mgrid[y:y + h, x:x + w]
    z = camera.points(us.astype(float), vs.astype(float), depth[y:y + h, x:x + w].astype(float))[..., 2]
    mask[y:y + h, x:x + w] = np.nan_to_num(z, nan=-np.inf) > table_height + config.min_depth_step
    return mask


def moved_share(mask: np.ndarray, depth_before: np.ndarray, depth_after: np.ndarray,
                config: JudgeConfig = JudgeConfig()) -> float:
    """Share of the mask's pixels (valid in both depth images) whose depth changed beyond the noise."""
    if mask.shape != depth_before.shape or depth_after.shape != depth_before.shape:
        raise ValueError(f"mask {mask.shape} and depth images {depth_before.shape}, {depth_after.shape} differ")
    before, after = depth_before[mask], depth_after[mask]
    valid = np.isfinite(before) & np.isfinite(after)
    if not valid.any():
        return float("nan")
    before, after = before[valid], after[valid]
    threshold = np.maximum(config.n_sigma * config.depth_noise_k * before ** 2, config.min_depth_step)
    return float(np.mean(np.abs(after - before) > threshold))


def judge(fingers_on_something: int, moved: float, config: JudgeConfig = JudgeConfig()) -> Verdict:
    """Success when enough fingers stopped on something and the object left its place (NaN `moved`: the
    place cannot be seen, the hand decides alone)."""
    held = fingers_on_something >= config.min_fingers
    left = bool(np.isnan(moved) or moved >= config.moved_share)
    return Verdict(held and left, int(fingers_on_something), moved)
