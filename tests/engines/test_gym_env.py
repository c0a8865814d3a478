"""The simulated task as a Gymnasium environment: gymnasium's env_checker passes, a vector of two runs 8 steps,
each grasp's reward its judged success (the probe runs in a process of its own: it builds OMPL planners)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")

PROBE = Path(__file__).with_name("gym_probe.py")
OUTCOMES = {"success", "missed", "slipped", "collision", "unreachable", "plan_failed", "error"}


def test_the_grasp_environment_passes_the_checker_and_runs_vectorised():
    done = subprocess.run([sys.executable, str(PROBE)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["box_shape"] == [2, 4] and len(seen["rewards"]) == 8
    graded = [(r, o) for rewards, outcomes in zip(seen["rewards"], seen["outcomes"]) if outcomes
              for r, o in zip(rewards, outcomes)]
    assert len(graded) >= 8  # every other vector step is a grasp of each env (the next one autoresets)
    assert all(o in OUTCOMES and r == float(o == "success") for r, o in graded)
    assert seen["refusals"] == ["unknown reset options ['colour'] (known: object_id, placement, pose)",
                                "unknown object 'no_such_object'"]
    assert seen["chosen"][0] == seen["chosen"][1]  # the placement's seed decides, not reset's
