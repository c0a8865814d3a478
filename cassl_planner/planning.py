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

A search is bounded by a count: it may make `max_checks` collision checks (every check after those reads
"in collision", so nothing it finds later counts), and it runs in slices of SLICE s that end once the checks are
spent. Whether and how a seeded search succeeds thus depends on the request alone, not on the machine's load;
the wall-clock budget only guards against a search that cannot spend its checks (and says so).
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

SLICE = 0.05  # s of one OMPL solve call: a search that has spent its checks stops within about this long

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
    checks: int = 0  # collision checks the search made (those of the simplification not counted)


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
        self.checks, self.max_checks = 0, 0  # of the search in progress; 0: not counting
        self.simplifier = og.PathSimplifier(self.si)
        self.planners: dict[str, object] = {}
        self.name = ""
        self.select(planner)
        self.ss.setup()

    def _valid(self, state) -> bool:
        if self.max_checks:
            self.checks += 1
            if self.checks > self.max_checks:
                return False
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

    def plan(self, start, goal, max_checks: int, budget: float, seed: int = 0) -> PlanOutcome:
        """A collision-free path start -> goal found within `max_checks` collision checks (both must be valid),
        or after `budget` seconds of a search that has not spent them; with a seed > 0, from that seed's
        random numbers alone."""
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
        self.checks, self.max_checks = 0, max(1, int(max_checks))
        try:
            solved = False
            while not solved and self.checks <= self.max_checks and time.perf_counter() - t0 < budget:
                self.ss.solve(min(SLICE, max(1e-3, budget - (time.perf_counter() - t0))))
                solved = self.ss.haveExactSolutionPath()
        finally:
            checks, self.max_checks = min(self.checks, max_checks), 0
        solve_time = time.perf_counter() - t0
        if not solved:
            why = (f"within {max_checks} collision checks" if self.checks > max_checks else
                   f"within {budget:.3f} s (after {checks} of its {max_checks} collision checks)")
            return PlanOutcome(None, f"{self.name} found no path {why}", solve_time, checks=checks)
        path = self.ss.getSolutionPath()
        t1 = time.perf_counter()
        if self.simplify:
            simplifier.reduceVertices(path)
            simplifier.ropeShortcutPath(path)
        waypoints = np.array([[path.getState(k)[i] for i in range(7)] for k in range(path.getStateCount())])
        return PlanOutcome(waypoints, "", solve_time, time.perf_counter() - t1, checks)
