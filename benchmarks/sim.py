"""Sim benchmark: physics-only trial time, 640x480 RGB-D render time, trial time with the arm moved from home,
and the quasi-random success rate, printed as JSON.

Usage: python benchmarks/sim.py [--trials 200] [--split set_a] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from cassl_sim import calibration, objects
from cassl_sim.world import SimWorld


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
        "render_640x480": render_times(True, 20),
        "render_640x480_tiny": render_times(False, 5),
        "quasi_random": {k: fast[k] for k in ("split", "seed", "trials", "success_rate", "outcomes")},
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
