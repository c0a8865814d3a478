"""Seeded table scenes rendered by the sim, with ground truth from its segmentation and clean depth."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cassl_base.camera import Camera
from cassl_base.description import camera_pose
from cassl_sim import objects
from cassl_sim.world import SimWorld

BACKGROUND_FRAMES = 5


@dataclass
class Truth:
    bbox: tuple[int, int, int, int]  # x, y, w, h of the segmentation mask
    top: float  # highest point of the object's rendered surface, base_link z [m]
    area: int


def sim_camera(world: SimWorld) -> Camera:
    intr = world.intrinsics
    position, rotation = camera_pose()
    return Camera(intr.fx, intr.fy, intr.cx, intr.cy, position, rotation)


def truths(world: SimWorld, frame, bodies: list[int]) -> list[Truth]:
    """Ground truth of each body from a clean frame with segmentation."""
    cam = sim_camera(world)
    out = []
    for body in bodies:
        mask = (frame.seg & ((1 << 24) - 1)) == body
        mask &= frame.seg >= 0
        vs, us = np.nonzero(mask)
        if len(us) == 0:
            out.append(Truth((0, 0, 0, 0), float("nan"), 0))
            continue
        points = cam.points(us.astype(float), vs.astype(float), frame.depth[vs, us].astype(float))
        out.append(Truth((int(us.min()), int(vs.min()), int(us.max() - us.min() + 1), int(vs.max() - vs.min() + 1)),
                         float(points[:, 2].max()), int(mask.sum())))
    return out


def iou(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> float:
    ax1, ay1, bx1, by1 = a[0] + a[2], a[1] + a[3], b[0] + b[2], b[1] + b[3]
    w = max(0, min(ax1, bx1) - max(a[0], b[0]))
    h = max(0, min(ay1, by1) - max(a[1], b[1]))
    inter = w * h
    return inter / float(a[2] * a[3] + b[2] * b[3] - inter) if inter else 0.0


def background_frames(world: SimWorld, n: int = BACKGROUND_FRAMES) -> list:
    return [world.render(noise=True) for _ in range(n)]


def place_scene(world: SimWorld, rng: np.random.Generator, count: int = 1, pool: str = "train",
                min_separation: float = 0.14) -> list[int]:
    """Place `count` random library objects at seeded, separated spots on the table; returns their bodies."""
    world.clear_objects()
    ids = objects.splits()[pool]
    spots: list[tuple[float, float]] = []
    while len(spots) < count:
        x, y = rng.uniform(0.56, 0.72), rng.uniform(-0.16, 0.16)
        if all(np.hypot(x - a, y - b) >= min_separation for a, b in spots):
            spots.append((x, y))
    bodies = []
    for x, y in spots:
        spec = objects.get(ids[int(rng.integers(len(ids)))])
        bodies.append(world.place(spec, x=float(x), y=float(y), yaw=float(rng.uniform(-np.pi, np.pi)),
                                  random_tilt=False).body)
    return bodies
