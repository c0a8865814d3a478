"""The sim's arm controller: control_msgs/FollowJointTrajectory on arm_controller/follow_joint_trajectory, as
a Fetch's, and cassl_msgs/ExecuteTrajectory on guarded_move (a motion that stops on the hand's contact), both
over the shared world's joint motors; free-space motions kinematic with `kinematic_free_space`."""

from __future__ import annotations

import dataclasses
import math
import threading
from dataclasses import dataclass

import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from sensor_msgs.msg import JointState

from cassl_base import description as rd
from cassl_base.actions import RESULT_TIMEOUT
from cassl_base.ros_time import time_msg, to_seconds
from cassl_msgs.action import ExecuteTrajectory
from cassl_sim.handlers.shared_world import SharedWorld
from cassl_sim.trial import APPROACH_STOP_FORCE
from cassl_sim.world import TIMESTEP, JointPath
from control_msgs.action import FollowJointTrajectory

SETTLE_TIME = 0.5  # s the arm may take to reach a trajectory's last point
TRACKING_TOLERANCE = 0.05  # rad
VELOCITY_MARGIN = 1.05  # a trajectory may ask this much over a joint's velocity limit
KINEMATIC_RESOLUTION = 0.02  # rad (L2 in joint space) between the checks of a kinematic free-space motion

DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING = (
    "done", "canceled", "invalid joints", "invalid", "collision", "tracking")


@dataclass
class ArmOutcome:
    """How an arm motion ended: its kind (DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING), a
    readable message, and whether the hand touched something on the way."""
    kind: str
    message: str
    contact: bool = False
    final_state: JointState | None = None


def validate_trajectory(names, points) -> tuple[str, tuple[list[float], list[list[float]]] | None]:
    """Check a JointTrajectory's content; return (error message or '', (times, positions in ARM_JOINTS order))."""
    names = list(names)
    if sorted(names) != sorted(rd.ARM_JOINTS):
        return f"joint_names must be the 7 arm joints {list(rd.ARM_JOINTS)}, got {names}", None
    order = [names.index(j) for j in rd.ARM_JOINTS]
    if not points:
        return "trajectory has no points", None
    times, positions = [], []
    for k, point in enumerate(points):
        t = to_seconds(point.time_from_start)
        q = list(point.positions)
        if len(q) != 7:
            return f"point {k} has {len(q)} positions, expected 7", None
        q = [q[i] for i in order]
        if not all(math.isfinite(v) for v in q):
            return f"point {k} has a non-finite position", None
        for j, v in enumerate(q):
            if not rd.ARM_LOWER[j] - 1e-9 <= v <= rd.ARM_UPPER[j] + 1e-9:
                return (f"point {k}: {rd.ARM_JOINTS[j]} = {v:.4f} rad beyond its limits "
                        f"[{rd.ARM_LOWER[j]:.4f}, {rd.ARM_UPPER[j]:.4f}]"), None
        if times and t <= times[-1]:
            return f"point {k}: time_from_start {t:.4f} s does not increase (previous {times[-1]:.4f} s)", None
        times.append(t)
        positions.append(q)
    return "", (times, positions)


class ArmController:
    """The arm's actions over the shared world; guarded_move only with the sim's own services (on a real arm
    the guarded_move node serves it)."""

    def __init__(self, node: Node, shared: SharedWorld, group, guarded: bool) -> None:
        self.shared = shared
        self.server = ActionServer(node, FollowJointTrajectory, "arm_controller/follow_joint_trajectory",
                                   self._follow_joint_trajectory, goal_callback=self._arm_goal,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT, callback_group=group,
                                   result_timeout=RESULT_TIMEOUT)
        self.guarded_server = ActionServer(node, ExecuteTrajectory, "guarded_move", self._guarded_move,
                                           goal_callback=self._arm_goal,
                                           cancel_callback=lambda _: CancelResponse.ACCEPT,
                                           callback_group=group, result_timeout=RESULT_TIMEOUT) if guarded else None

    def _arm_goal(self, _goal) -> GoalResponse:
        return GoalResponse.REJECT if "arm" in self.shared.busy else GoalResponse.ACCEPT

    def _follow_joint_trajectory(self, handle):
        """control_msgs/FollowJointTrajectory, as a Fetch's arm_controller: INVALID_JOINTS, INVALID_GOAL,
        PATH_TOLERANCE_VIOLATED when the arm hits something, GOAL_TOLERANCE_VIOLATED when it ends off its last
        point (goal_tolerance positions, or TRACKING_TOLERANCE), else SUCCESSFUL."""
        goal, result = handle.request, FollowJointTrajectory.Result()
        codes = FollowJointTrajectory.Result
        tolerances = {t.name: t.position for t in goal.goal_tolerance if t.position > 0}
        unknown = [t.name for t in [*goal.path_tolerance, *goal.goal_tolerance] if t.name not in rd.ARM_JOINTS]
        if goal.multi_dof_trajectory.points or goal.multi_dof_trajectory.joint_names:
            outcome = ArmOutcome(INVALID, "this arm has no multi-DOF joints: multi_dof_trajectory must be empty")
        elif unknown:
            outcome = ArmOutcome(INVALID_JOINTS, f"tolerances for unknown joints {unknown}")
        else:
            goal_tolerance = [tolerances.get(j, TRACKING_TOLERANCE) for j in rd.ARM_JOINTS]
            feedback = FollowJointTrajectory.Feedback(joint_names=list(rd.ARM_JOINTS))

            def report(now: float, _progress: float, desired: np.ndarray, actual: np.ndarray) -> None:
                feedback.header.stamp = time_msg(now)
                feedback.desired.positions, feedback.actual.positions = desired.tolist(), actual.tolist()
                feedback.error.positions = (desired - actual).tolist()
                handle.publish_feedback(feedback)

            outcome = self._run_arm(handle, goal.trajectory, False, goal_tolerance, report)
        result.error_code = {DONE: codes.SUCCESSFUL, INVALID_JOINTS: codes.INVALID_JOINTS, INVALID: codes.INVALID_GOAL,
                             COLLISION: codes.PATH_TOLERANCE_VIOLATED, TRACKING: codes.GOAL_TOLERANCE_VIOLATED,
                             CANCELED: codes.SUCCESSFUL}[outcome.kind]
        result.error_string = outcome.message
        return self._finish(handle, outcome, result)

    def _guarded_move(self, handle):
        """cassl_msgs/ExecuteTrajectory: a trajectory that, with stop_on_contact, stops on the physics step the
        hand touches the table or presses on an object; the result says what the hand touches."""
        goal, result = handle.request, ExecuteTrajectory.Result()
        feedback = ExecuteTrajectory.Feedback()

        def report(_now: float, progress: float, _desired: np.ndarray, _actual: np.ndarray) -> None:
            feedback.progress = progress
            handle.publish_feedback(feedback)

        outcome = self._run_arm(handle, goal.trajectory, goal.stop_on_contact, [TRACKING_TOLERANCE] * 7, report)
        code = ExecuteTrajectory.Goal
        result.error_code = {DONE: code.ERROR_NONE, INVALID_JOINTS: code.ERROR_INVALID_TRAJECTORY,
                             INVALID: code.ERROR_INVALID_TRAJECTORY, COLLISION: code.ERROR_COLLISION,
                             TRACKING: code.ERROR_TRACKING, CANCELED: code.ERROR_NONE}[outcome.kind]
        result.message, result.contact = outcome.message, outcome.contact
        result.final_state = outcome.final_state
        with self.shared.lock:
            result.touched = self.shared.world.hand_touches()
        return self._finish(handle, outcome, result)

    @staticmethod
    def _finish(handle, outcome: ArmOutcome, result):
        if outcome.kind == CANCELED:
            handle.canceled()
        elif outcome.kind == DONE:
            handle.succeed()
        else:
            handle.abort()
        return result

    def _run_arm(self, handle, trajectory, stop_on_contact: bool, goal_tolerance: list[float],
                 report) -> ArmOutcome:
        """Check and follow a JointTrajectory (the one motion both arm actions share); `report(sim time,
        fraction done, desired and actual positions)` publishes feedback every FEEDBACK_PERIOD s of wall time.
        The outcome's final_state is the joint state as the motion ends, read while the arm is still busy: the
        camera, paused in fast-forwarded motions, resumes only after it."""
        with self.shared.goal("arm"):
            outcome = self._follow(handle, trajectory, stop_on_contact, goal_tolerance, report)
            return dataclasses.replace(outcome, final_state=self._joint_state_msg())

    def _follow(self, handle, trajectory, stop_on_contact: bool, goal_tolerance: list[float],
                report) -> ArmOutcome:
        if sorted(trajectory.joint_names) != sorted(rd.ARM_JOINTS):
            return ArmOutcome(INVALID_JOINTS, f"joint_names must be the 7 arm joints {list(rd.ARM_JOINTS)}, "
                                              f"got {list(trajectory.joint_names)}")
        error, spec = validate_trajectory(trajectory.joint_names, trajectory.points)
        if error:
            return ArmOutcome(INVALID, error)
        with self.shared.lock:
            times, positions = spec
            if times[0] > 0:
                times, positions = [0.0] + times, [self.shared.world.arm_positions()] + positions
            path = JointPath(times, positions)
            error = self._speed_error(path) or self._start_error(path)
            kinematic = (not error and self.shared.kinematic_free_space and not stop_on_contact
                         and self.shared.world.gripper.is_open() and not self.shared.world.hand_touches())
        if error:
            return ArmOutcome(INVALID, error)
        if kinematic:
            touched = self.shared.on_sim_thread(lambda: self.shared.world.move_kinematic(path, KINEMATIC_RESOLUTION))
            if touched:
                return ArmOutcome(COLLISION, f"arm hit something (the {touched}, kinematic free-space motion)")
            return ArmOutcome(DONE, "done (kinematic free-space motion)")
        with self.shared.lock:
            self.shared.world.start_path(path)
            start = self.shared.world.time
        hand = self.shared.world.hand_links
        state = {"contact": False, "status": ""}
        canceled = threading.Event()

        def moving_on() -> bool:  # on the simulation thread, after each step
            touches = self.shared.world.touching_contacts()
            if any(link not in hand for link, _, _ in touches):
                state["status"] = "arm hit something"
            elif touches:
                state["contact"] = True
                if stop_on_contact and (any(body == self.shared.world.table for _, body, _ in touches)
                                        or sum(f for _, _, f in touches) > APPROACH_STOP_FORCE):
                    state["status"] = "stopped on contact"
            if canceled.is_set():
                state["status"] = "canceled"
            if state["status"]:
                self.shared.world.stop_path()
                return True
            return self.shared.world.path_done()

        def on_feedback() -> None:
            if handle.is_cancel_requested:
                canceled.set()
            with self.shared.lock:
                now, actual = self.shared.world.time, np.array(self.shared.world.arm_positions())
            elapsed = now - start
            report(now, min(1.0, elapsed / max(path.duration, 1e-9)), path.sample(elapsed)[0], actual)

        self.shared.until(moving_on, on_feedback)
        contact, status = state["contact"], state["status"]
        if status == "canceled":
            return ArmOutcome(CANCELED, "canceled", contact)
        if status == "arm hit something":
            return ArmOutcome(COLLISION, status, contact)
        if not status:
            end = self.shared.world.steps + round(SETTLE_TIME / TIMESTEP)
            target, tolerance = np.array(positions[-1]), np.array(goal_tolerance)
            self.shared.until(lambda: self.shared.world.steps >= end or
                        np.all(np.abs(np.array(self.shared.world.arm_positions()) - target) < tolerance / 5))
            with self.shared.lock:
                off = np.abs(np.array(self.shared.world.arm_positions()) - target)
            if np.any(off > tolerance):
                j = int(np.argmax(off - tolerance))
                return ArmOutcome(TRACKING, f"final position off by {off[j]:.3f} rad on {rd.ARM_JOINTS[j]}",
                                  contact)
        return ArmOutcome(DONE, status or "done", contact)

    def _start_error(self, path: JointPath) -> str:
        """A path must start where the arm is (within the tracking tolerance), as a real controller checks."""
        off = np.abs(path.positions[0] - np.array(self.shared.world.arm_positions()))
        if off.max() > TRACKING_TOLERANCE:
            j = int(np.argmax(off))
            return (f"the first point is {off[j]:.3f} rad from the arm's position on {rd.ARM_JOINTS[j]} "
                    f"(tolerance {TRACKING_TOLERANCE} rad)")
        return ""

    def _speed_error(self, path: JointPath) -> str:
        for k in range(len(path.times) - 1):
            rate = np.abs(np.diff(path.positions[k:k + 2], axis=0)[0]) / (path.times[k + 1] - path.times[k])
            over = rate > np.asarray(rd.ARM_VELOCITY) * VELOCITY_MARGIN
            if over.any():
                j = int(np.argmax(over))
                return (f"segment {k} needs {rate[j]:.3f} rad/s on {rd.ARM_JOINTS[j]}, limit {rd.ARM_VELOCITY[j]} "
                        "rad/s (timestamps too close)")
        return ""

    def _joint_state_msg(self) -> JointState:
        with self.shared.lock:
            names, pos, vel, eff = self.shared.world.joint_states()
            now = self.shared.world.time
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = time_msg(now)
        return msg
