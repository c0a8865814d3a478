"""Planner-test helpers: OMPL runs in a child process (plan_probe.py), never in pytest's."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from cassl_base import description as rd
from cassl_base import grasp_pose as gp

PROBE = Path(__file__).with_name("plan_probe.py")


def run_probe(requests: list[dict], config: dict | None = None, timeout: float = 120,
              solve_slice: float | None = None) -> list[dict]:
    """Answer planning requests in a fresh process (OMPL solving in slices of `solve_slice` s, else planning.py's);
    asserts it exits 0 without an abort message."""
    job = json.dumps({"config": config or {}, "requests": requests,
                      **({"slice": solve_slice} if solve_slice else {})})
    proc = subprocess.run([sys.executable, str(PROBE)], input=job, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "free()" not in proc.stderr and "Aborted" not in proc.stderr, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def grasp_request(rng: np.random.Generator, budget: float = 2.0) -> dict:
    """A seeded pre-grasp query from HOME: an object in the workspace, random controls, a second object."""
    x, y = rng.uniform(0.58, 0.68), rng.uniform(-0.10, 0.10)
    height = rng.uniform(0.04, 0.12)
    theta, alpha, beta = rng.uniform(-np.pi, np.pi), np.radians(rng.uniform(-10, 10)), np.radians(rng.uniform(-30, 30))
    position, quaternion = gp.grasp_pose(x, y, 0.70 + height, 0.70, rng.uniform(0, 1), alpha, beta, theta)
    pre = position - gp.approach_axis(quaternion) * gp.PRE_GRASP_DISTANCE
    other_y = y - 0.22 if y > 0 else y + 0.22
    return {"start_names": list(rd.ARM_JOINTS), "start_positions": list(rd.HOME),
            "goal_position": pre.tolist(), "goal_quaternion": list(quaternion),
            "obstacles": [["0", [x, y, 0.70 + height / 2], [0.035, 0.035, height / 2]],
                          ["1", [x + 0.05, other_y, 0.75], [0.03, 0.03, 0.05]]],
            "allowed_contacts": ["0"], "time_budget": budget}
