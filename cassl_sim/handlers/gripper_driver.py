"""The sim's gripper driver: the Robotiq 3-finger driver's interfaces over the shared world's hand
(control_msgs/GripperCommand on gripper/gripper_cmd, robotiq_3f_interfaces ChangeGraspingMode and Status)."""

from __future__ import annotations

import numpy as np
from rclpy.action import ActionServer, GoalResponse
from rclpy.node import Node

from cassl_base import description as rd
from cassl_base.actions import RESULT_TIMEOUT
from cassl_base.hand import (
    CLOSED_POSITION,
    FORCE_RANGE,
    MODE_PINCH,
    MODE_WIDE,
    MODES_OF_ROBOTIQ,
    ROBOTIQ_MODES,
    SPREAD,
    force_of,
    validate_gripper_command,
)
from cassl_sim.gripper import CLOSE_RATE, FINGER_SHARE, PROXIMAL_LEVER, STALL_RATE
from cassl_sim.handlers.shared_world import SharedWorld
from cassl_sim.trial import TIPS_CROSSED
from cassl_sim.world import TIMESTEP
from control_msgs.action import GripperCommand
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status
from robotiq_3f_interfaces.srv import ChangeGraspingMode

GRIPPER_TIMEOUT = 2.5  # s (sim) for a close or open to finish
SQUEEZE_TIME = 0.15  # s after the fingers stall


class GripperDriver:
    """The hand's action, mode service and status over the shared world; the node publishes the status with
    the joint states (`hand_status`)."""

    def __init__(self, node: Node, shared: SharedWorld, group) -> None:
        self.node, self.shared = node, shared
        self.server = ActionServer(node, GripperCommand, "gripper/gripper_cmd", self._gripper_cmd,
                                   goal_callback=self._gripper_goal, callback_group=group,
                                   result_timeout=RESULT_TIMEOUT)
        self.mode_srv = node.create_service(ChangeGraspingMode, "gripper/change_grasping_mode",
                                            self._change_grasping_mode, callback_group=group)
        self.status_pub = node.create_publisher(Status, "gripper/status", 10)

    def _change_grasping_mode(self, request, response):
        """robotiq_3f_interfaces/ChangeGraspingMode: set the mode's spread and open the fingers (as the real
        hand re-opens on a mode change); answers when done. No scissor mode here."""
        mode = MODES_OF_ROBOTIQ.get(request.mode.mode)
        if mode is None or "gripper" in self.shared.busy:
            reason = "the gripper is busy" if mode is not None else (
                f"grasping mode {request.mode.mode} not supported (0 basic, 1 pinch, 2 wide)")
            self.node.get_logger().error(f"change_grasping_mode: {reason}")
            response.success = False
            return response
        with self.shared.goal("gripper"):
            self._open(mode)
        response.success = True
        return response

    def _gripper_goal(self, goal) -> GoalResponse:
        """Refuse a GripperCommand this hand cannot do (named in the log, as the real driver does)."""
        error = validate_gripper_command(goal.command.position, goal.command.max_effort)
        if error or "gripper" in self.shared.busy:
            self.node.get_logger().error(f"gripper_cmd: {error or 'the gripper is busy'}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _gripper_cmd(self, handle):
        """control_msgs/GripperCommand, normalised as the Robotiq driver's: position 0 opens in the current
        mode, 1 closes with the grip force max_effort gives (cassl_base.hand.force_of) and squeezes."""
        command = handle.request.command
        closing = command.position == CLOSED_POSITION
        with self.shared.goal("gripper"):
            if closing:
                self._close(force_of(command.max_effort), handle)
            else:
                self._open(None, handle)
            result = self._gripper_state(GripperCommand.Result(), command.max_effort if closing else 0.0, closing)
        handle.succeed()
        return result

    def _gripper_state(self, msg, effort: float, closing: bool):
        """Fill a GripperCommand result or feedback: opening (0 open .. 1 closed, the fingers' mean),
        effort, stalled and reached_goal (open; closed with no finger stopped on something)."""
        with self.shared.lock:
            g = self.shared.world.gripper
            low, high = rd.PROXIMAL_RANGE
            msg.position = float(np.clip((np.mean(g.positions()) - low) / (high - low), 0.0, 1.0))
            msg.effort = float(effort)
            msg.stalled = bool(closing and g.stalled())
            msg.reached_goal = not g.touching() if closing else g.is_open()
        return msg

    def _open(self, mode: int | None, handle=None) -> None:
        """Open the fingers (in `mode`, else the current one): at once when the hand touches nothing and
        `kinematic_free_space` is on, else driven until open."""
        def open_kinematic() -> bool:
            if self.shared.world.gripper.touching():
                return False
            self.shared.world.gripper.reset(self.shared.world.gripper.mode if mode is None else mode)
            return True
        if self.shared.kinematic_free_space and self.shared.on_sim_thread(open_kinematic):
            return
        with self.shared.lock:
            start = self.shared.world.steps
            self.shared.world.gripper.open(mode)
        open_time = min((rd.PROXIMAL_RANGE[1] - rd.PROXIMAL_RANGE[0]) / CLOSE_RATE, 1.0)
        self.shared.until(lambda: (self.shared.world.steps - start) * TIMESTEP > min(GRIPPER_TIMEOUT, open_time),
                    self._gripper_feedback(handle, 0.0, False))

    def _close(self, force: float, handle) -> None:
        """Close with `force` N until every finger stalls (or nothing is left to catch), then squeeze."""
        with self.shared.lock:
            start = self.shared.world.steps
            self.shared.world.gripper.close(force)

        def finished() -> bool:  # on the simulation thread, after each step
            elapsed = (self.shared.world.steps - start) * TIMESTEP
            g = self.shared.world.gripper
            return elapsed > GRIPPER_TIMEOUT or (elapsed > 0.1 and g.stalled()) or (
                min(g.positions()) > TIPS_CROSSED and not g.touching())  # nothing is left to catch

        self.shared.until(finished, self._gripper_feedback(handle, handle.request.command.max_effort, True))
        end = self.shared.world.steps + round(SQUEEZE_TIME / TIMESTEP)
        self.shared.until(lambda: self.shared.world.steps >= end)

    def _gripper_feedback(self, handle, effort: float, closing: bool):
        """What `_until` runs while the fingers move: GripperCommand feedback (none for a mode change)."""
        if handle is None:
            return lambda: None
        return lambda: handle.publish_feedback(self._gripper_state(GripperCommand.Feedback(), effort, closing))

    def hand_status(self) -> Status:
        """robotiq_3f_interfaces/Status of the hand now (under the lock): per finger its position (0 open ..
        255 closed), current (its motor torque over the most grip force's), the commanded position, and
        OBJECT_DETECTED_CLOSING/OPENING (Gripper.stopped_on_something), MOVING or AT_REQUESTED_POSITION."""
        g, status = self.shared.world.gripper, Status()
        low, high = rd.PROXIMAL_RANGE
        stopped, echo = g.stopped_on_something(), 255 if g.closing else 0
        states = self.shared.world.pb.getJointStates(self.shared.world.robot, [fg.proximal for fg in g.fingers])
        for fg, (angle, rate, _, torque) in zip(g.fingers, states):  # position, velocity, reactions, motor torque
            if fg.name in stopped:
                code = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING if g.closing else (
                    ObjectDetectionStatus.OBJECT_DETECTED_OPENING)
            elif abs(rate) >= STALL_RATE:
                code = ObjectDetectionStatus.MOVING
            else:
                code = ObjectDetectionStatus.AT_REQUESTED_POSITION
            full = FORCE_RANGE[1] * FINGER_SHARE[fg.name] * PROXIMAL_LEVER
            setattr(status, f"finger_{fg.name}_object_detection", ObjectDetectionStatus(status=code))
            setattr(status, f"finger_{fg.name}_position", int(round(255 * np.clip((angle - low) / (high - low), 0, 1))))
            setattr(status, f"finger_{fg.name}_current", int(round(255 * min(1.0, abs(torque) / full))))
            setattr(status, f"finger_{fg.name}_cmd_echo", echo)
        spread_low, spread_high = SPREAD[MODE_PINCH], SPREAD[MODE_WIDE]
        status.scissor_position = int(round(255 * (SPREAD[g.mode] - spread_low) / (spread_high - spread_low)))
        status.scissor_cmd_echo = status.scissor_position
        status.scissor_object_detection.status = ObjectDetectionStatus.AT_REQUESTED_POSITION
        status.mode.mode = ROBOTIQ_MODES[g.mode]
        return status
