"""What a coarser physics step would cost: quasi-random trials of the one trial (benchmarks/grasps.py over
cassl/Grasp-v0) at the sim's step (1/240 s) and at coarser ones, on the same controls, objects, placements and
patch draws, printed as JSON.

Physics is the largest part of a trial's CPU (benchmarks/profile_nodes.py), and its cost is a count of steps.
This asks, before anything in the sim changes, whether the outcomes would: each setting runs in its own process
(the step is set in cassl_sim.world and in every sim module that reads it); per setting the success rate with its
Wilson 95% interval, the outcomes, the CPU time per trial (reset, placement, perception and grasp); per coarser
setting the paired comparison with the sim's step (agreement, the trials only one of them grasped, exact McNemar
p).

Usage: python benchmarks/physics_step.py [--trials 400] [--rates 240,120,180] [--split set_a] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections import Counter

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

import numpy as np  # noqa: E402

from cassl.report.stats import mcnemar_exact, rate_with_interval  # noqa: E402

SUCCESS = "success"


def run_setting(rate: int, trials: int, split: str, seed: int) -> dict:
    """The trials at a step of 1/rate s, in this process (called in a child per setting)."""
    from grasps import quasi_random

    import cassl_sim.world as world_module
    from cassl_sim.gym_env import GraspEnv

    for name, module in list(sys.modules.items()):  # every sim module that bound the world's step
        if name.startswith("cassl_sim") and hasattr(module, "TIMESTEP"):
            module.TIMESTEP = 1.0 / rate
    assert world_module.TIMESTEP == 1.0 / rate
    env = GraspEnv(split=split, use_egl=False)
    outcomes, cpu = [], []
    for grasp in quasi_random(env, trials, env.objects, seed):
        outcomes.append(grasp.outcome)
        cpu.append(grasp.cpu_s)
    env.close()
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
        os._exit(0)  # it built planners (cassl_sim.gym_env)
    rates = [int(r) for r in args.rates.split(",")]
    runs = {}
    for rate in rates:
        child = subprocess.run([sys.executable, __file__, "--child", str(rate), "--trials", str(args.trials),
                                "--split", args.split, "--seed", str(args.seed)], capture_output=True, text=True,
                               check=True)
        runs[rate] = json.loads(child.stdout)
    base = rates[0]
    out = {"trial": "the one trial (cassl/Grasp-v0)", "trials": args.trials, "split": args.split, "seed": args.seed,
           "machine": {"cpus": os.cpu_count()},
           "settings": {f"{r}_hz": summary(r, runs[r]) for r in rates},
           "paired_with_base": {f"{r}_hz": paired(runs[base]["outcomes"], runs[r]["outcomes"]) for r in rates[1:]}}
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())


if __name__ == "__main__":
    main()
