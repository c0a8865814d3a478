"""What a coarser physics step would cost: the sim's own quasi-random trials at the sim's step (1/240 s) and at
coarser ones, on the same design rows, objects and patch draws, printed as JSON.

Physics is the largest part of sim_world's CPU (benchmarks/profile_nodes.py), and its cost is a count of
steps. This asks, before anything in the sim changes, whether the outcomes would: each setting runs in its
own process (the step is set where the world and the trial read it, `cassl_sim.world.TIMESTEP` and
`cassl_sim.trial.TIMESTEP`), the trials of cassl_sim.calibration.controls_trial in fast mode; per setting the
success rate with its Wilson 95% interval, the outcomes, the CPU time per trial; per coarser setting the paired
comparison with the sim's step (agreement, the trials only one of them grasped, exact McNemar p).

Usage: python benchmarks/physics_step.py [--trials 400] [--rates 240,120,180] [--split set_a] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections import Counter

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

import numpy as np  # noqa: E402

from cassl.report.stats import mcnemar_exact, rate_with_interval  # noqa: E402
from cassl_sim.trial import SUCCESS  # noqa: E402


def run_setting(rate: int, trials: int, split: str, seed: int) -> dict:
    """The trials at a step of 1/rate s, in this process (called in a child per setting)."""
    import cassl_sim.trial as trial_module
    import cassl_sim.world as world_module

    world_module.TIMESTEP = trial_module.TIMESTEP = 1.0 / rate
    from cassl_sim import calibration, objects
    from cassl_sim.world import SimWorld

    world = SimWorld(seed=seed, use_egl=False, include_head=False)
    rng = np.random.default_rng(seed)
    ids = objects.splits()[split]
    outcomes, cpu = [], []
    try:
        for k, c in enumerate(calibration.sobol_controls(trials, seed)):
            world.clear_objects()
            world.reset_robot()
            placed = world.place(objects.get(ids[k % len(ids)]))
            t0 = time.process_time()
            outcomes.append(calibration.controls_trial(world, placed, c, rng, fast=True).outcome)
            cpu.append(time.process_time() - t0)
    finally:
        world.close()
    return {"outcomes": outcomes, "cpu_s": cpu}


def summary(rate: int, run: dict) -> dict:
    success = [o == SUCCESS for o in run["outcomes"]]
    return {"step_s": 1.0 / rate, "success": rate_with_interval(sum(success), len(success)),
            "outcomes": dict(sorted(Counter(run["outcomes"]).items())),
            "cpu_per_trial_median_s": float(np.median(run["cpu_s"])),
            "cpu_per_trial_mean_s": float(np.mean(run["cpu_s"]))}


def paired(base: list[str], other: list[str]) -> dict:
    a = [o == SUCCESS for o in base]
    b = [o == SUCCESS for o in other]
    only_base = sum(x and not y for x, y in zip(a, b))
    only_other = sum(y and not x for x, y in zip(a, b))
    return {"same_outcome": sum(x == y for x, y in zip(base, other)) / len(base),
            "same_success": sum(x == y for x, y in zip(a, b)) / len(a),
            "only_base_grasped": only_base, "only_this_grasped": only_other,
            "mcnemar_p": mcnemar_exact(only_base, only_other)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--rates", default="240,120,180", help="physics rates [Hz]; the first is the base")
    ap.add_argument("--split", default="set_a")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        result = run_setting(args.child, args.trials, args.split, args.seed)
        os.write(_STDOUT, json.dumps(result).encode())
        return
    rates = [int(r) for r in args.rates.split(",")]
    runs = {}
    for rate in rates:
        child = subprocess.run([sys.executable, __file__, "--child", str(rate), "--trials", str(args.trials),
                                "--split", args.split, "--seed", str(args.seed)], capture_output=True, text=True,
                               check=True)
        runs[rate] = json.loads(child.stdout)
    base = rates[0]
    out = {"trials": args.trials, "split": args.split, "seed": args.seed, "machine": {"cpus": os.cpu_count()},
           "settings": {f"{r}_hz": summary(r, runs[r]) for r in rates},
           "paired_with_base": {f"{r}_hz": paired(runs[base]["outcomes"], runs[r]["outcomes"]) for r in rates[1:]}}
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())


if __name__ == "__main__":
    main()
