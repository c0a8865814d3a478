"""Joint-space motion planning with OMPL 1.7.0 (its real EST, or another geometric planner) over the 7
arm joints, with validity from a `CollisionWorld` (ROS-free; import only in a process that leaves with
os._exit: OMPL 1.7.0 aborts while its objects are destroyed at interpreter exit).

One `ArmPlanner` holds one SimpleSetup and one instance of each planner it has used, for the life of the
process (never freed). A seeded request gets a planner and a path simplifier of its own, created right
after OMPL's seed generator is reset to the request's seed: their random numbers then come from that seed
alone, so the same request always gives the same path whatever was planned before (OMPL logs an error
about changing the seed after sampling started, which holds only for the generators that already exist:
it is silenced for that call). Motions are checked every `resolution` rad (L2 in joint space); the collision
margin should cover what the arm moves between two checks (see docs/perception_planner.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from cassl_base import description as rd
from cassl_planner.collision import CollisionWorld

PLANNERS = {
    "EST": og.EST,
    "BiEST": og.BiEST,
    "ProjEST": og.ProjEST,
    "RRTConnect": og.RRTConnect,
    "RRT": og.RRT,
    "KPIECE1": og.KPIECE1,
    "BKPIECE1": og.BKPIECE1,
    "PRM": og.PRM,
}


@dataclass
class PlanOutcome:
    """Waypoints (n x 7, start first) or None, why not, and the seconds spent solving and simplifying."""

    waypoints: np.ndarray | None
    message: str
    solve_time: float
    simplify_time: float = 0.0


def set_seed(seed: int) -> None:
    """Seed OMPL's seed generator with seed + 1: the random numbers of every planner, sampler and simplifier
    created from now on (the ones that exist keep theirs)."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)  # "changing seed now will not lead to deterministic sampling": not for new ones
    ou.RNG.setSeed(int(seed) + 1)  # OMPL refuses 0
    ou.setLogLevel(level)


class ArmPlanner:
    """OMPL over the 7 arm joints, with one long-lived SimpleSetup."""

    def __init__(self, world: CollisionWorld, planner: str = "EST", resolution: float = 0.02,
                 planner_range: float = 0.0, goal_bias: float = 0.05, simplify: bool = True) -> None:
        ou.setLogLevel(ou.LOG_WARN)
        self.world = world
        self.space = ob.RealVectorStateSpace(7)
        bounds = ob.RealVectorBounds(7)
        for i, (lo, hi) in enumerate(zip(rd.ARM_LOWER, rd.ARM_UPPER)):
            bounds.setLow(i, lo)
            bounds.setHigh(i, hi)
        self.space.setBounds(bounds)
        self.ss = og.SimpleSetup(self.space)
        self.si = self.ss.getSpaceInformation()
        self.checker = ob.StateValidityCheckerFn(self._valid)
        self.ss.setStateValidityChecker(self.checker)
        self.si.setStateValidityCheckingResolution(resolution / self.space.getMaximumExtent())
        self.resolution = resolution
        self.planner_range = planner_range
        self.goal_bias = goal_bias
        self.simplify = simplify
        self.simplifier = og.PathSimplifier(self.si)
        self.planners: dict[str, object] = {}
        self.name = ""
        self.select(planner)
        self.ss.setup()

    def _valid(self, state) -> bool:
        return self.world.free([state[i] for i in range(7)])

    def select(self, name: str) -> None:
        """Use planner `name` (a key of PLANNERS) from now on."""
        if name not in PLANNERS:
            raise ValueError(f"unknown planner '{name}'; known: {', '.join(PLANNERS)}")
        if name not in self.planners:
            self.planners[name] = self._new_planner(name)
        self.ss.setPlanner(self.planners[name])
        self.name = name

    def _new_planner(self, name: str):
        planner = PLANNERS[name](self.si)
        if self.planner_range > 0 and hasattr(planner, "setRange"):
            planner.setRange(self.planner_range)
        if hasattr(planner, "setGoalBias"):
            planner.setGoalBias(self.goal_bias)
        return planner

    def _state(self, q) -> ob.State:
        state = ob.State(self.space)
        for i, v in enumerate(q):
            state[i] = float(v)
        return state

    def plan(self, start, goal, budget: float, seed: int = 0) -> PlanOutcome:
        """A collision-free path start -> goal found within `budget` seconds (both must be valid); with a
        seed > 0, from that seed's random numbers alone."""
        t0 = time.perf_counter()
        simplifier = self.simplifier
        if seed:
            set_seed(seed)
            self.ss.setPlanner(self._new_planner(self.name))
            simplifier = og.PathSimplifier(self.si)
        else:
            self.ss.setPlanner(self.planners[self.name])
        self.ss.clear()
        self.ss.setStartAndGoalStates(self._state(start), self._state(goal))
        solved = self.ss.solve(max(1e-3, budget))
        solve_time = time.perf_counter() - t0
        if not (solved and self.ss.haveExactSolutionPath()):
            return PlanOutcome(None, f"{self.name} found no path within {budget:.3f} s", solve_time)
        path = self.ss.getSolutionPath()
        t1 = time.perf_counter()
        if self.simplify:
            simplifier.reduceVertices(path)
            simplifier.ropeShortcutPath(path)
        waypoints = np.array([[path.getState(k)[i] for i in range(7)] for k in range(path.getStateCount())])
        return PlanOutcome(waypoints, "", solve_time, time.perf_counter() - t1)
