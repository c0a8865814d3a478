"""The planner service's logic without ROS: validate a request, find the goal (IK for a TCP pose),
check it, plan, simplify and time-parameterise (ROS-free; it loads OMPL, so see planning.py on exiting).

Result codes are PlanArm's (requests.py). IK is bounded by its restarts (a count: the answer does not depend on
the machine's load), the OMPL search by its collision checks (a count too, planning.py).
"""

from __future__ import annotations

import math
import time

import numpy as np

from cassl_base import description as rd
from cassl_base.transforms import quaternion_matrix
from cassl_planner.collision import Box, CollisionWorld, table_box
from cassl_planner.ik import LOWER, UPPER, ArmIK
from cassl_planner.planning import ArmPlanner, set_seed
from cassl_planner.requests import (
    GOAL_IN_COLLISION,
    INVALID_REQUEST,
    LIMIT_TOLERANCE,
    NO_PLAN,
    OK,
    UNREACHABLE,
    PlannerConfig,
    PlanResult,
    arm_positions,
    finite,
    limits_error,
)
from cassl_planner.timing import parameterise


class PlannerCore:
    """Collision world + IK + OMPL planner, one per process."""

    def __init__(self, config: PlannerConfig) -> None:
        error = config.check()
        if error:
            raise ValueError(error)
        self.config = config
        set_seed(config.seed)
        self.rng = np.random.default_rng(config.seed)
        self.default_table = table_box() if math.isnan(config.table_height) else table_box(config.table_height)
        self.world = CollisionWorld(self.default_table, config.collision_margin, config.self_margin)
        self.ik = ArmIK()
        self.planner = ArmPlanner(self.world, config.planner, config.resolution, config.planner_range,
                                  config.goal_bias, config.simplify)

    def select_planner(self, name: str) -> None:
        self.planner.select(name)
        self.config.planner = name

    def plan(self, start_names, start_positions, goal_position=None, goal_quaternion=None, goal_joints=(),
             obstacles: list[Box] = (), allowed_contacts=(), table_height: float | None = None,
             max_checks: int = 0, time_budget: float = 0.0, seed: int = 0) -> PlanResult:
        """Plan from a named start to a TCP pose (base_link) or, when goal_joints is given, a joint goal; with
        a seed > 0 the IK restarts and OMPL draw from it alone (the same request gives the same answer)."""
        t0 = time.perf_counter()
        result = self._plan(start_names, start_positions, goal_position, goal_quaternion, list(goal_joints),
                            list(obstacles), set(allowed_contacts), table_height, int(max_checks), time_budget,
                            int(seed))
        result.planning_time = time.perf_counter() - t0
        return result

    def _plan(self, start_names, start_positions, goal_position, goal_quaternion, goal_joints, obstacles,
              allowed, table_height, max_checks, time_budget, seed) -> PlanResult:
        if not (math.isfinite(time_budget) and time_budget >= 0):
            return PlanResult(INVALID_REQUEST, f"time_budget must be >= 0 s, got {time_budget}")
        if max_checks < 0:
            return PlanResult(INVALID_REQUEST, f"max_checks must be >= 0, got {max_checks}")
        budget = time_budget or self.config.time_budget
        start, error = arm_positions(start_names, start_positions)
        if start is None:
            return PlanResult(INVALID_REQUEST, error)
        error = limits_error(start, "start", LIMIT_TOLERANCE)
        if error:
            return PlanResult(INVALID_REQUEST, error)
        start = np.clip(start, LOWER, UPPER)
        rotation = None
        if goal_joints:
            if len(goal_joints) != 7:
                return PlanResult(INVALID_REQUEST, f"goal_joints has {len(goal_joints)} values, expected 7")
            goal = np.array(goal_joints, dtype=float)
            if not finite(goal):
                return PlanResult(INVALID_REQUEST, "goal_joints has a non-finite value")
            error = limits_error(goal, "goal_joints", 0.0)
            if error:
                return PlanResult(INVALID_REQUEST, error)
        else:
            if goal_position is None or goal_quaternion is None:
                return PlanResult(INVALID_REQUEST, "neither goal_joints nor goal_pose given")
            if not (finite(goal_position) and finite(goal_quaternion)):
                return PlanResult(INVALID_REQUEST, "goal_pose has a non-finite value")
            norm = float(np.linalg.norm(goal_quaternion))
            if abs(norm - 1.0) > 0.01:
                return PlanResult(INVALID_REQUEST, f"goal_pose orientation is not a unit quaternion (norm {norm:.4f})")
            rotation = quaternion_matrix(goal_quaternion)
        if table_height is not None and not math.isfinite(table_height):
            return PlanResult(INVALID_REQUEST, "table height is not finite")
        try:
            self.world.set_table(self.default_table if table_height is None else table_box(table_height))
            self.world.set_obstacles(obstacles, allowed)
        except ValueError as exc:
            return PlanResult(INVALID_REQUEST, str(exc))
        start_contacts = self.world.contacts(start)
        if start_contacts:
            return PlanResult(INVALID_REQUEST, f"start state is in collision with {', '.join(start_contacts)}")
        if rotation is not None:
            rng = np.random.default_rng(seed) if seed else self.rng
            ik = self.ik.solve(goal_position, rotation, rng, seed=start, restarts=self.config.ik_restarts,
                               accept=self.world.free)
            tried = f"{ik.attempts} IK seeds, {ik.seconds:.3f} s"
            if ik.rejected is not None:
                return PlanResult(GOAL_IN_COLLISION, f"every IK solution for the goal pose is in collision "
                                                     f"(the last with {', '.join(self.world.contacts(ik.rejected))}; "
                                                     f"{tried})")
            if ik.q is None:
                return PlanResult(UNREACHABLE, f"no IK solution for the goal pose ({tried})")
            goal = ik.q
        contacts = self.world.contacts(goal)
        if contacts:
            return PlanResult(GOAL_IN_COLLISION, f"goal configuration is in collision with {', '.join(contacts)}")
        outcome = self.planner.plan(start, goal, max_checks or self.config.max_checks, budget, seed)
        if outcome.waypoints is None:
            return PlanResult(NO_PLAN, outcome.message, goal=goal)
        c = self.config
        times, positions, velocities = parameterise(outcome.waypoints, rd.ARM_VELOCITY, [c.acceleration] * 7,
                                                    c.velocity_scale, c.sample_period)
        return PlanResult(OK, f"{self.planner.name}: {len(outcome.waypoints)} waypoints, {times[-1]:.2f} s long, "
                              f"solved in {outcome.solve_time:.3f} s ({outcome.checks} collision checks)",
                          times, positions, velocities, goal=goal)
