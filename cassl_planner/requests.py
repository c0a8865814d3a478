"""Planning requests without OMPL or ROS: PlanArm's result codes, the planner's parameters, the result, and
the checks a request must pass (tests and the node import this; only core.py loads OMPL)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cassl_base import description as rd
from cassl_planner.ik import LOWER, UPPER

# PlanArm.RESULT_*: UNREACHABLE = no IK solution, NO_PLAN = no path within the search's checks (or time guard)
OK, INVALID_REQUEST, UNREACHABLE, GOAL_IN_COLLISION, NO_PLAN = range(5)
LIMIT_TOLERANCE = 0.01  # rad a start may lie beyond a limit (it is clamped)


@dataclass
class PlannerConfig:
    """Planner parameters (config/planner.yaml documents each)."""

    planner: str = "EST"
    max_checks: int = 20000
    time_budget: float = 5.0
    resolution: float = 0.02
    collision_margin: float = 0.02
    self_margin: float = 0.01
    planner_range: float = 1.0
    goal_bias: float = 0.5
    simplify: bool = True
    velocity_scale: float = 0.5
    acceleration: float = 1.5
    sample_period: float = 0.05
    ik_restarts: int = 30
    seed: int = 0
    table_height: float = float("nan")  # NaN: the workcell's nominal table (or the detections' H_table)

    def check(self) -> str:
        """'' or what is wrong."""
        if not (self.max_checks >= 1 and self.time_budget > 0 and self.resolution > 0 and self.collision_margin >= 0
                and self.self_margin >= 0
                and 0 < self.velocity_scale <= 1 and self.acceleration > 0 and self.sample_period > 0
                and self.ik_restarts >= 1 and 0 <= self.goal_bias <= 1 and self.planner_range >= 0):
            return ("need max_checks >= 1; time_budget, resolution, acceleration, sample_period > 0; collision_margin, "
                    "self_margin >= 0; velocity_scale in (0, 1], ik_restarts >= 1, goal_bias in [0, 1], "
                    "planner_range >= 0")
        return ""


@dataclass
class PlanResult:
    """What the service answers: a code, a message and (for OK) the timed trajectory in ARM_JOINTS order."""

    code: int
    message: str
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))
    planning_time: float = 0.0
    goal: np.ndarray | None = None


def finite(values) -> bool:
    return all(math.isfinite(v) for v in values)


def arm_positions(names, positions) -> tuple[np.ndarray | None, str]:
    """The 7 arm joints (ARM_JOINTS order) out of a named joint state, or (None, why not)."""
    names, positions = list(names), list(positions)
    if len(names) != len(positions):
        return None, f"start has {len(names)} names but {len(positions)} positions"
    if len(set(names)) != len(names):
        return None, "start has repeated joint names"
    missing = [j for j in rd.ARM_JOINTS if j not in names]
    if missing:
        return None, f"start lacks arm joints {missing} (needs the 7 arm joints {list(rd.ARM_JOINTS)})"
    q = np.array([positions[names.index(j)] for j in rd.ARM_JOINTS], dtype=float)
    if not finite(q):
        return None, "start has a non-finite position"
    return q, ""


def limits_error(q: np.ndarray, what: str, tolerance: float) -> str:
    for j, v in enumerate(q):
        if not LOWER[j] - tolerance <= v <= UPPER[j] + tolerance:
            return f"{what}: {rd.ARM_JOINTS[j]} = {v:.4f} rad beyond its limits [{LOWER[j]:.4f}, {UPPER[j]:.4f}]"
    return ""
