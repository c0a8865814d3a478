"""Planner benchmark: IK and OMPL planning times over seeded grasp queries, printed as JSON.

Each query puts a box object (4-12 cm tall) at a random spot of the sim's workspace, draws grasp controls
uniformly over the paper's ranges (theta, alpha, beta, h_G), and asks for the pre-grasp pose from HOME:
IK (collision-free, HOME-seeded, random restarts) first, then each planner plans from HOME to that same
joint goal with the object as an obstacle the hand may touch and a second object nearby it may not.
Planning time is OMPL's solve plus simplification, checks the collision checks a solved search made; success
rates count queries with an IK solution.
Leaves with os._exit (OMPL 1.7.0). Usage: python benchmarks/planner.py [--queries 100] [--max-checks 20000]
[--budget 5.0]
[--planners EST,RRTConnect] [--goal-bias 0.5] [--range 1.0] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

# pybullet's C code prints a banner on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from cassl_base import description as rd  # noqa: E402
from cassl_base.workcell import TABLE_HEIGHT, WORKSPACE  # noqa: E402
from cassl_planner.collision import Box  # noqa: E402
from cassl_planner.core import PlannerCore  # noqa: E402
from cassl_planner.grasp import grasp_poses  # noqa: E402
from cassl_planner.requests import PlannerConfig  # noqa: E402

PLANNERS = ("EST", "RRTConnect")


def _stats(values: list[float]) -> dict:
    if not values:
        return {"median_ms": None, "p95_ms": None, "max_ms": None}
    v = np.array(values) * 1e3
    return {"median_ms": round(float(np.median(v)), 2), "p95_ms": round(float(np.percentile(v, 95)), 2),
            "max_ms": round(float(v.max()), 2)}


def _query(rng: np.random.Generator) -> tuple[list[Box], np.ndarray, np.ndarray]:
    x, y = rng.uniform(*WORKSPACE[0]), rng.uniform(*WORKSPACE[1])
    height = rng.uniform(0.04, 0.12)
    theta, alpha, beta = rng.uniform(-np.pi, np.pi), np.radians(rng.uniform(-10, 10)), np.radians(rng.uniform(-30, 30))
    poses = grasp_poses(x, y, TABLE_HEIGHT + height, TABLE_HEIGHT, rng.uniform(0, 1), alpha, beta, theta)
    side = -1.0 if y > 0 else 1.0
    boxes = [Box("0", (x, y, TABLE_HEIGHT + height / 2), (0.03, 0.03, height / 2)),
             Box("1", (x + 0.04, y + side * 0.2, TABLE_HEIGHT + 0.05), (0.03, 0.03, 0.05))]
    return boxes, poses.pre_grasp, poses.rotation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=100)
    parser.add_argument("--max-checks", type=int, default=PlannerConfig.max_checks)
    parser.add_argument("--budget", type=float, default=PlannerConfig.time_budget, help="s, the search's guard")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument("--goal-bias", type=float, default=PlannerConfig.goal_bias)
    parser.add_argument("--range", type=float, default=PlannerConfig.planner_range, help="rad, 0: OMPL's default")
    args = parser.parse_args()
    core = PlannerCore(PlannerConfig(seed=args.seed, goal_bias=args.goal_bias, planner_range=args.range))
    world, planner = core.world, core.planner
    rng = np.random.default_rng(args.seed)
    ik_times, ik_failures, goals = [], 0, []
    for _ in range(args.queries):
        boxes, position, rotation = _query(rng)
        world.set_obstacles(boxes, {"0"})
        result = core.ik.solve(position, rotation, rng, seed=rd.HOME, restarts=core.config.ik_restarts,
                               accept=world.free)
        ik_times.append(result.seconds)
        if result.q is None:
            ik_failures += 1
        else:
            goals.append((boxes, result.q))
    report = {"queries": args.queries, "max_checks": args.max_checks, "budget_s": args.budget, "seed": args.seed,
              "goal_bias": args.goal_bias,
              "range": args.range, "collision_margin": core.config.collision_margin,
              "resolution": core.config.resolution,
              "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
              "ik": {**_stats(ik_times), "solved": args.queries - ik_failures,
                     "unreachable_rate": round(ik_failures / args.queries, 3)}}
    for name in args.planners.split(","):
        core.select_planner(name)
        times, counts = [], []
        for boxes, goal in goals:
            world.set_obstacles(boxes, {"0"})
            outcome = planner.plan(rd.HOME, goal, args.max_checks, args.budget)
            if outcome.waypoints is not None:
                times.append(outcome.solve_time + outcome.simplify_time)
                counts.append(outcome.checks)
        solved = len(times)
        checks = {"median": int(np.median(counts)), "p95": int(np.percentile(counts, 95)), "max": max(counts)} \
            if counts else None
        report[name] = {**_stats(times), "checks": checks, "success_rate": round(solved / max(1, len(goals)), 3),
                        "planned": solved, "attempted": len(goals)}
    checks = np.random.default_rng(1).uniform(rd.ARM_LOWER, rd.ARM_UPPER, (2000, 7))
    t0 = time.perf_counter()
    for q in checks:
        world.free(q)
    report["collision_check_us"] = round((time.perf_counter() - t0) / len(checks) * 1e6, 1)
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(report, indent=2) + "\n").encode())
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
