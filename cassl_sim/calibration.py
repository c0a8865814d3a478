"""Calibration batch: grasp trials with quasi-random (Sobol) controls over the full Table I ranges (ROS-free).

Measures what the paper's quasi-random sensitivity batch measured (~21% success on the real robot). The patch
centre (x_G, y_G) is drawn uniformly inside the object's tight bounding box on the table, as the paper samples patches
inside the detection's box; H_pc is the object's true top (perception, issue 4, estimates it from the depth
image instead).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from cassl_base import grasp_pose
from cassl_base.workcell import TABLE_HEIGHT
from cassl_sim import objects, trial
from cassl_sim.world import SimWorld

# Table I, in the order theta, alpha, beta, height, mode, force (angles in rad).
CONTROL_RANGES: dict[str, tuple[float, float]] = {
    "theta": (-math.pi, math.pi),
    "alpha": (math.radians(-10), math.radians(10)),
    "beta": (math.radians(-30), math.radians(30)),
    "height": (0.0, 1.0),
    "mode": (0.0, 2.0),
    "force": (15.0, 60.0),
}


@dataclass(frozen=True)
class Controls:
    theta: float
    alpha: float
    beta: float
    height: float
    mode: int
    force: float


def controls_from_unit(u) -> Controls:
    """Map a point of the unit 6-cube to controls (mode: the third of [0, 1) it falls in)."""
    vals = [lo + float(x) * (hi - lo) for x, (lo, hi) in zip(u, CONTROL_RANGES.values())]
    return Controls(vals[0], vals[1], vals[2], vals[3], min(2, int(float(u[4]) * 3)), vals[5])


def sobol_controls(n: int, seed: int) -> list[Controls]:
    """The first n points of a scrambled Sobol sequence (drawn as a power-of-2 block)."""
    sampler = qmc.Sobol(d=6, scramble=True, seed=seed)
    points = sampler.random_base2(max(0, math.ceil(math.log2(max(n, 1)))))[:n]
    return [controls_from_unit(u) for u in points]


def controls_trial(world: SimWorld, placed, c: Controls, rng: np.random.Generator, fast: bool = True,
                   shake: bool = False) -> trial.TrialResult:
    """One trial of `placed` with controls `c`; the patch centre is drawn from `rng`."""
    lo, hi = world.object_bounds(placed)
    x, y = float(rng.uniform(lo[0], hi[0])), float(rng.uniform(lo[1], hi[1]))
    pos, quat = grasp_pose.grasp_pose(x, y, hi[2], TABLE_HEIGHT, c.height, c.alpha, c.beta, c.theta)
    return trial.run_trial(world, placed, pos, quat, c.mode, c.force, fast=fast, shake=shake)


def run_batch(n: int, split: str = "set_a", seed: int = 0, fast: bool = True) -> dict:
    """Success rate and outcome counts of n quasi-random trials cycling through a split's objects."""
    world = SimWorld(seed=seed, use_egl=False, include_head=False)
    rng = np.random.default_rng(seed)
    ids = objects.splits()[split]
    outcomes: Counter[str] = Counter()
    times = []
    try:
        for k, c in enumerate(sobol_controls(n, seed)):
            world.clear_objects()
            world.reset_robot()
            placed = world.place(objects.get(ids[k % len(ids)]))
            result = controls_trial(world, placed, c, rng, fast=fast)
            outcomes[result.outcome] += 1
            times.append(result.wall_time)
    finally:
        world.close()
    return {"trials": n, "split": split, "seed": seed, "success_rate": outcomes[trial.SUCCESS] / n,
            "outcomes": dict(sorted(outcomes.items())), "trial_time_median_s": float(np.median(times)),
            "trial_time_p95_s": float(np.percentile(times, 95))}
