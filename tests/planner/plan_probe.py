"""Runs PlannerCore requests in a process of its own (OMPL 1.7.0 must not load in pytest's process).

stdin: JSON {"config": {...PlannerConfig fields}, "slice": optional s of one OMPL solve call, "requests": [{kwargs
of PlannerCore.plan, obstacles as [name, centre, half_extents], "planner": optional name}]}; stdout: one JSON
list of results. Leaves with os._exit(0).
"""

import json
import os
import sys

from cassl_planner import planning
from cassl_planner.collision import Box
from cassl_planner.core import PlannerConfig, PlannerCore


def main() -> None:
    job = json.load(sys.stdin)
    planning.SLICE = job.get("slice", planning.SLICE)
    core = PlannerCore(PlannerConfig(**job.get("config", {})))
    out = []
    for request in job["requests"]:
        planner = request.pop("planner", None)
        if planner:
            core.select_planner(planner)
        request["obstacles"] = [Box(n, tuple(c), tuple(h)) for n, c, h in request.get("obstacles", [])]
        r = core.plan(**request)
        out.append({"code": r.code, "message": r.message, "times": r.times.tolist(),
                    "positions": r.positions.tolist(), "velocities": r.velocities.tolist(),
                    "planning_time": r.planning_time, "goal": None if r.goal is None else r.goal.tolist()})
    print(json.dumps(out))
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
