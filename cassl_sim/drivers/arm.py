"""The sim's arm driver (ROS-free): a JointTrajectory followed with the world's joint motors, checked as a real
controller checks it (joints, limits, speeds, the start where the arm is), stopping when an arm link hits
something or, with stop_on_contact, when the hand touches the table or presses on an object; free-space motions
kinematic with the physics' `kinematic_free_space`. handlers/arm_controller.py serves it as the Fetch's
FollowJointTrajectory and as guarded_move; the in-process robot calls it directly."""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from cassl_base import description as rd
from cassl_base.ros_time import time_msg, to_seconds
from cassl_sim.drivers.physics import Physics
from cassl_sim.world import TIMESTEP, JointPath

APPROACH_STOP_FORCE = 15.0  # N, summed hand-object normal force that stops a guarded move
SETTLE_TIME = 0.5  # s the arm may take to reach a trajectory's last point
TRACKING_TOLERANCE = 0.05  # rad
VELOCITY_MARGIN = 1.05  # a trajectory may ask this much over a joint's velocity limit
KINEMATIC_RESOLUTION = 0.02  # rad (L2 in joint space) between the checks of a kinematic free-space motion

DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING = (
    "done", "canceled", "invalid joints", "invalid", "collision", "tracking")
Report = Callable[[float, float, np.ndarray, np.ndarray], None]  # (sim time, fraction done, desired, actual)


@dataclass
class ArmOutcome:
    """How an arm motion ended: its kind (DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING), a
    readable message, whether the hand touched something on the way, the joint state as it ended and what the
    hand touches then ('table' and/or object ids)."""
    kind: str
    message: str
    contact: bool = False
    final_state: JointState | None = None
    touched: tuple[str, ...] = ()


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


class ArmDriver:
    """The arm over the physics' world."""

    def __init__(self, physics: Physics) -> None:
        self.physics = physics

    def follow(self, trajectory: JointTrajectory, stop_on_contact: bool = False,
               goal_tolerance: Sequence[float] = (TRACKING_TOLERANCE,) * 7, report: Report | None = None,
               canceled: Callable[[], bool] = lambda: False) -> ArmOutcome:
        """Check and follow a JointTrajectory (the one motion of every arm action); with stop_on_contact, stop
        on the step the hand touches the table or presses on an object. `report(sim time, fraction done,
        desired and actual positions)` and `canceled()` are asked now and then while another thread steps (the
        graph's feedback and cancel requests). The outcome's final_state and touched are read as the motion
        ends, while the arm is still busy: the graph's camera, paused in fast-forwarded motions, resumes only
        after it."""
        with self.physics.goal("arm"):
            outcome = self._follow(trajectory, stop_on_contact, list(goal_tolerance), report, canceled)
            with self.physics.lock:
                touched = tuple(self.physics.world.hand_touches())
            return dataclasses.replace(outcome, final_state=self.joint_state(), touched=touched)

    def _follow(self, trajectory, stop_on_contact: bool, goal_tolerance: list[float], report: Report | None,
                canceled_now: Callable[[], bool]) -> ArmOutcome:
        if sorted(trajectory.joint_names) != sorted(rd.ARM_JOINTS):
            return ArmOutcome(INVALID_JOINTS, f"joint_names must be the 7 arm joints {list(rd.ARM_JOINTS)}, "
                                              f"got {list(trajectory.joint_names)}")
        error, spec = validate_trajectory(trajectory.joint_names, trajectory.points)
        if error:
            return ArmOutcome(INVALID, error)
        with self.physics.lock:
            times, positions = spec
            if times[0] > 0:
                times, positions = [0.0] + times, [self.physics.world.arm_positions()] + positions
            path = JointPath(times, positions)
            error = self._speed_error(path) or self._start_error(path)
            kinematic = (not error and self.physics.kinematic_free_space and not stop_on_contact
                         and self.physics.world.gripper.is_open() and not self.physics.world.hand_touches())
        if error:
            return ArmOutcome(INVALID, error)
        if kinematic:
            touched = self.physics.on_sim_thread(lambda: self.physics.world.move_kinematic(path, KINEMATIC_RESOLUTION))
            if touched:
                return ArmOutcome(COLLISION, f"arm hit something (the {touched}, kinematic free-space motion)")
            return ArmOutcome(DONE, "done (kinematic free-space motion)")
        with self.physics.lock:
            self.physics.world.start_path(path)
            start = self.physics.world.time
        hand = self.physics.world.hand_links
        state = {"contact": False, "status": ""}
        canceled = threading.Event()

        def moving_on() -> bool:  # on the simulation thread, after each step
            touches = self.physics.world.touching_contacts()
            if any(link not in hand for link, _, _ in touches):
                state["status"] = "arm hit something"
            elif touches:
                state["contact"] = True
                if stop_on_contact and (any(body == self.physics.world.table for _, body, _ in touches)
                                        or sum(f for _, _, f in touches) > APPROACH_STOP_FORCE):
                    state["status"] = "stopped on contact"
            if canceled.is_set():
                state["status"] = "canceled"
            if state["status"]:
                self.physics.world.stop_path()
                return True
            return self.physics.world.path_done()

        def on_feedback() -> None:
            if canceled_now():
                canceled.set()
            if report is None:
                return
            with self.physics.lock:
                now, actual = self.physics.world.time, np.array(self.physics.world.arm_positions())
            elapsed = now - start
            report(now, min(1.0, elapsed / max(path.duration, 1e-9)), path.sample(elapsed)[0], actual)

        self.physics.until(moving_on, on_feedback)
        contact, status = state["contact"], state["status"]
        if status == "canceled":
            return ArmOutcome(CANCELED, "canceled", contact)
        if status == "arm hit something":
            return ArmOutcome(COLLISION, status, contact)
        if not status:
            end = self.physics.world.steps + round(SETTLE_TIME / TIMESTEP)
            target, tolerance = np.array(positions[-1]), np.array(goal_tolerance)
            self.physics.until(lambda: self.physics.world.steps >= end or
                        np.all(np.abs(np.array(self.physics.world.arm_positions()) - target) < tolerance / 5))
            with self.physics.lock:
                off = np.abs(np.array(self.physics.world.arm_positions()) - target)
            if np.any(off > tolerance):
                j = int(np.argmax(off - tolerance))
                return ArmOutcome(TRACKING, f"final position off by {off[j]:.3f} rad on {rd.ARM_JOINTS[j]}",
                                  contact)
        return ArmOutcome(DONE, status or "done", contact)

    def _start_error(self, path: JointPath) -> str:
        """A path must start where the arm is (within the tracking tolerance), as a real controller checks."""
        off = np.abs(path.positions[0] - np.array(self.physics.world.arm_positions()))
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

    def joint_state(self) -> JointState:
        """The robot's joint state now, stamped with the sim time (its arm, then its hand)."""
        with self.physics.lock:
            names, pos, vel, eff = self.physics.world.joint_states()
            now = self.physics.world.time
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = time_msg(now)
        return msg
