"""Sim benchmark: physics-only trial time, 640x480 RGB-D render time, trial time with the arm moved from home,
the free-space move home -> pre-grasp kinematic (what sim_world's `kinematic_free_space` does) against the same
path in dynamics, and the quasi-random success rate, printed as JSON.

Usage: python benchmarks/sim.py [--trials 200] [--split set_a] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from cassl_base import description as rd  # noqa: E402
from cassl_base import grasp_pose  # noqa: E402
from cassl_sim import calibration, objects  # noqa: E402
from cassl_sim.world import JointPath, SimWorld  # noqa: E402


def render_times(use_egl: bool, frames: int) -> dict:
    world = SimWorld(seed=0, use_egl=use_egl)
    try:
        world.place(objects.get(objects.splits()["set_a"][0]))
        world.render()  # first frame builds the GL state
        times = []
        for _ in range(frames):
            t0 = time.perf_counter()
            world.render()
            times.append(time.perf_counter() - t0)
        return {"renderer": "egl" if world.egl else "tiny", "median_s": float(np.median(times)),
                "p95_s": float(np.percentile(times, 95))}
    finally:
        world.close()


def transit_times(n: int, seed: int) -> dict:
    """Home -> pre-grasp of n quasi-random grasps (at 0.8 of the velocity limits): set kinematically with
    checks every 0.02 rad, and followed by the motors in physics; the same paths."""
    world = SimWorld(seed=seed, use_egl=False)
    kinematic, dynamic, rng = [], [], np.random.default_rng(seed)
    try:
        for k, c in enumerate(calibration.sobol_controls(n, seed)):
            world.clear_objects()
            world.reset_robot()
            placed = world.place(objects.get(objects.splits()["set_a"][k % 10]))
            lo, hi = world.object_bounds(placed)
            pos, quat = grasp_pose.grasp_pose(float(rng.uniform(lo[0], hi[0])), float(rng.uniform(lo[1], hi[1])),
                                              hi[2], lo[2], c.height, c.alpha, c.beta, c.theta)
            q_pre = world.ik(pos - grasp_pose.approach_axis(quat) * grasp_pose.PRE_GRASP_DISTANCE, quat)
            if q_pre is None:
                continue
            path = JointPath.through([rd.HOME, q_pre], 0.8)
            t0 = time.perf_counter()
            world.move_kinematic(path)
            kinematic.append(time.perf_counter() - t0)
            world.reset_robot()
            t0 = time.perf_counter()
            world.start_path(path)
            while not world.path_done():
                world.step()
            dynamic.append(time.perf_counter() - t0)
    finally:
        world.close()
    return {"paths": len(kinematic), "kinematic_median_s": float(np.median(kinematic)),
            "kinematic_p95_s": float(np.percentile(kinematic, 95)), "dynamic_median_s": float(np.median(dynamic)),
            "dynamic_p95_s": float(np.percentile(dynamic, 95))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--arm-trials", type=int, default=20)
    parser.add_argument("--split", default="set_a")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    fast = calibration.run_batch(args.trials, args.split, args.seed, fast=True)
    arm = calibration.run_batch(args.arm_trials, args.split, args.seed, fast=False)
    out = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "physics_trial_fast": {"median_s": fast["trial_time_median_s"], "p95_s": fast["trial_time_p95_s"],
                               "trials": args.trials},
        "trial_with_arm_from_home": {"median_s": arm["trial_time_median_s"], "p95_s": arm["trial_time_p95_s"],
                                     "trials": args.arm_trials, "success_rate": arm["success_rate"]},
        "transit_home_to_pre_grasp": transit_times(args.arm_trials * 2, args.seed),
        "render_640x480": render_times(True, 20),
        "render_640x480_tiny": render_times(False, 5),
        "quasi_random": {k: fast[k] for k in ("split", "seed", "trials", "success_rate", "outcomes")},
    }
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())


if __name__ == "__main__":
    main()
