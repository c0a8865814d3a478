"""One grasp trial as a function over a robot (ROS-free: no node, no calls; messages pass through as data).

    reset (table cleared, arm home, background current) -> place the planned object -> perceive it -> choose
    the controls (the design row at a seeded patch, or the policy's answer) -> grasp poses -> plan to the
    pre-grasp -> the approach line (IK) -> the hand's mode -> to the pre-grasp, opening the hand -> the guarded
    approach (and a back-off when it stopped on the table) -> close -> a finger on something? -> lift -> judge.

`Robot` is what the trial asks of one robot; the graph's implementation is RobotClient (robot_client.py),
tests use fakes. A verb that cannot do its part raises TrialFailed (with the outcome) or NodeTimeout; the
trial ends there, and its TrialResult says how far it came.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from geometry_msgs.msg import Pose
from sensor_msgs.msg import Image

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator.failures import NodeTimeout, TrialFailed
from cassl.orchestrator.records import placement_pose
from cassl_base.camera import Intrinsics
from cassl_base.hand import effort_of
from cassl_learner import samplers
from cassl_msgs.msg import DetectedObject, DetectedObjects, GraspTrial
from cassl_planner import cartesian
from cassl_planner.grasp import grasp_poses_at_pixel
from cassl_planner.ik import ArmIK
from cassl_planner.joint_trajectory import Trajectory

TIMES = ("perception", "policy", "planning", "execution")  # what a trial's durations are summed under


@dataclass(frozen=True)
class Seen:
    """Perception's first detections after the placement, with the frames they came from (depth in metres)."""

    detections: DetectedObjects
    rgb: Image
    depth: np.ndarray

    @property
    def target(self) -> DetectedObject:
        """The object to grasp: the largest detection."""
        return max(self.detections.objects, key=lambda o: o.mask_area)


@dataclass(frozen=True)
class Decision:
    """The controls chosen and where: the patch centre (full-image pixels), and the model that chose, with the
    chosen patch's p_ij (all bins of all controls; empty when no model chose)."""

    choice: samplers.Choice
    patch: tuple[int, int]
    model_id: str = ""
    probabilities: tuple[float, ...] = ()


@dataclass(frozen=True)
class Moved:
    """How an arm motion ended: where the arm stopped and what the hand touched (guarded motions)."""

    positions: np.ndarray
    touched: tuple[str, ...] = ()


class Robot(Protocol):
    """What one grasp trial asks of a robot and of the policy it uses."""

    ik: ArmIK  # the arm's inverse kinematics (the straight lines of the approach, back-off and lift)

    def reset(self) -> float:
        """Clear the table and send the arm home, perception's background of the empty table current; the
        reset's time on the robot's clock [s]."""

    def place(self, object_id: str, seed: int, pose: Pose | None) -> tuple[Pose | None, float]:
        """Put the object there (None: where the seed says); the pose it lies at (None if unknown) and when."""

    def perceive(self, after: float) -> Seen:
        """The first detections of one object or more in frames stamped after `after` (NO_DETECTION: none in
        time)."""

    def choose(self, trial: PlannedTrial, sampling: Sampling, seen: Seen) -> Decision:
        """The policy's controls and patch for the target."""

    def camera(self) -> tuple[Intrinsics, np.ndarray, np.ndarray]:
        """The head camera's intrinsics, position and rotation in base_link."""

    def plan(self, after: float, position: np.ndarray, quaternion: np.ndarray, seen: Seen, seed: int) -> Trajectory:
        """A collision-free path of the arm from its state after `after` to the TCP pose, around the detections
        (the hand may enter the target's box)."""

    def set_mode(self, mode: int) -> None:
        """The hand's grasp mode (the spread of its fingers)."""

    def move(self, trajectory: Trajectory, what: str, guarded: bool = False, may_stop: bool = False,
             open_hand: bool = False) -> Moved:
        """Follow the trajectory (guarded: stop on a contact of the hand); may_stop: ending off the goal is no
        error (blocked on contact, or under a load); open_hand: open the hand meanwhile."""

    def close(self, effort: float) -> bool:
        """Close the hand with `effort` (0..1 of its force range); whether a finger stopped on something."""

    def arm_after_close(self) -> np.ndarray:
        """The arm's joints in a state published after the close (the squeeze may have pushed the arm)."""

    def held(self, placed: Pose, seen: Seen) -> tuple[bool, str]:
        """The judge after the lift: is the object held; if not, why (the trial's failure detail)."""


@dataclass
class TrialResult:
    """How far a trial came and how it ended (GraspTrial.OUTCOME_*), with what it saw, chose and timed."""

    outcome: int = GraspTrial.OUTCOME_ERROR
    detail: str = ""
    object_pose: Pose = field(default_factory=Pose)  # where the object was placed (unknown: the origin)
    seen: Seen | None = None
    decision: Decision | None = None
    grasp_pose: tuple[np.ndarray, np.ndarray] | None = None  # position, quaternion (x, y, z, w) in base_link
    times: dict[str, float] = field(default_factory=lambda: dict.fromkeys(TIMES, 0.0))
    total_time: float = 0.0
    error: str = ""  # the traceback of an unexpected exception

    @property
    def success(self) -> bool:
        return self.outcome == GraspTrial.OUTCOME_SUCCESS


def run_grasp_trial(robot: Robot, trial: PlannedTrial, sampling: Sampling) -> TrialResult:
    """Run one trial on the robot; every failure ends it with its outcome (an unexpected exception: ERROR,
    with its traceback in `error`)."""
    result = TrialResult()
    start = time.perf_counter()
    try:
        _trial(robot, trial, sampling, result)
        result.outcome = GraspTrial.OUTCOME_SUCCESS
    except TrialFailed as e:
        result.outcome, result.detail = e.outcome, e.detail
    except NodeTimeout as e:
        result.outcome, result.detail = GraspTrial.OUTCOME_TIMEOUT, str(e)
    except Exception as e:  # a trial is recorded whatever went wrong
        result.outcome, result.detail = GraspTrial.OUTCOME_ERROR, f"{type(e).__name__}: {e}"
        result.error = traceback.format_exc()
    result.total_time = time.perf_counter() - start
    return result


@contextmanager
def _timed(result: TrialResult, what: str) -> Iterator[None]:
    t0 = time.perf_counter()
    try:
        yield
    finally:
        result.times[what] += time.perf_counter() - t0


def quasi_random(trial: PlannedTrial, sampling: Sampling, seen: Seen) -> Decision:
    """The design row's controls at a patch centre drawn in the target's box from the trial's seed."""
    rng = np.random.default_rng(trial.seed)
    box = seen.target.bbox
    x = int(box.x_offset + rng.integers(box.width))
    y = int(box.y_offset + rng.integers(box.height))
    return Decision(samplers.quasi_random(sampling.values), (x, y))


def _trial(robot: Robot, trial: PlannedTrial, sampling: Sampling, result: TrialResult) -> None:
    reset_at = robot.reset()
    pose = placement_pose(trial.placement)
    placed, placed_at = robot.place(trial.object_id, trial.seed, pose)
    result.object_pose = placed or pose or result.object_pose
    with _timed(result, "perception"):
        seen = robot.perceive(placed_at)
    result.seen = seen
    with _timed(result, "policy"):
        if sampling.mode == "quasi_random":
            result.decision = quasi_random(trial, sampling, seen)
        else:
            result.decision = robot.choose(trial, sampling, seen)
    theta, alpha, beta, height, mode, force = result.decision.choice.values
    intr, camera_position, camera_rotation = robot.camera()
    target = seen.target
    poses = grasp_poses_at_pixel(*result.decision.patch, seen.depth, intr, camera_position, camera_rotation,
                                 target.height_pc, target.table_height, height, alpha, beta, theta)
    result.grasp_pose = (poses.grasp, poses.quaternion)

    with _timed(result, "planning"):
        to_pre = robot.plan(reset_at, poses.pre_grasp, poses.quaternion, seen, plan_seed(trial))
    ik = robot.ik
    approach = cartesian.approach(ik, to_pre.positions[-1], poses)
    if approach is None:
        raise TrialFailed(GraspTrial.OUTCOME_UNREACHABLE, "no IK solution along the approach line")
    robot.set_mode(int(round(mode)))  # before the arm moves: the sim checks a kinematic path with the mode's spread
    with _timed(result, "execution"):
        robot.move(to_pre, "to the pre-grasp", open_hand=True)
        stopped = robot.move(approach, "on approach", guarded=True, may_stop=True)
        if "table" in stopped.touched:  # back off so the fingertips can sweep
            back = cartesian.back_off(ik, stopped.positions, poses)
            if back is not None:
                robot.move(back, "backing off the table", may_stop=True)
        on_something = robot.close(effort_of(force))
    if not on_something:
        raise TrialFailed(GraspTrial.OUTCOME_MISSED, "no finger touches anything after closing")
    q_closed = robot.arm_after_close()
    with _timed(result, "execution"):
        robot.move(cartesian.lift(ik, q_closed), "while lifting", may_stop=True)
    held, detail = robot.held(result.object_pose, seen)
    if not held:
        raise TrialFailed(GraspTrial.OUTCOME_SLIPPED, detail)


def plan_seed(trial: PlannedTrial) -> int:
    """The planner seed of a trial (> 0: PlanArm's seed 0 means unseeded)."""
    return trial.seed % (2 ** 32 - 1) + 1
