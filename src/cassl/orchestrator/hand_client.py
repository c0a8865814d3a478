"""HandClient: one robot's 3-finger hand in the graph: gripper/gripper_cmd (control_msgs GripperCommand,
normalised), gripper/change_grasping_mode (Robotiq's numbers) and the hand's status published after a close."""

from __future__ import annotations

import time

from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from cassl.orchestrator.answers import fingers_closing_on_something
from cassl.orchestrator.calls import Caller, SafeActionClient
from cassl.orchestrator.failures import NodeTimeout, Rejected, TrialFailed
from cassl.orchestrator.sensors import Sensors
from cassl_base.hand import CLOSED_POSITION, OPEN_POSITION, ROBOTIQ_MODES
from cassl_msgs.msg import GraspTrial
from control_msgs.action import GripperCommand
from robotiq_3f_interfaces.msg import GraspingMode
from robotiq_3f_interfaces.srv import ChangeGraspingMode


class HandClient:
    """Sets the mode of, opens and closes one robot's hand (its nodes under `namespace`)."""

    def __init__(self, node: Node, namespace: str, group: CallbackGroup, calls: Caller, sensors: Sensors,
                 timeout: float) -> None:
        self.namespace, self.calls, self.sensors, self.timeout = namespace, calls, sensors, timeout
        self.gripper = SafeActionClient(node, GripperCommand, f"{namespace}/gripper/gripper_cmd",
                                        callback_group=group)
        self.grasping_mode = node.create_client(ChangeGraspingMode, f"{namespace}/gripper/change_grasping_mode",
                                                callback_group=group)
        self.closed = 0  # wall time [ns] the close's result came

    def ready(self) -> dict[str, bool]:
        ns = self.namespace
        return {f"{ns} gripper action": self.gripper.server_is_ready(),
                f"{ns}/gripper/change_grasping_mode": self.grasping_mode.service_is_ready()}

    def set_mode(self, mode: int) -> None:
        """Set before the arm moves, not beside it (a Robotiq hand re-opens on a mode change): in the sim the
        order of the two decided which spread a kinematic move to the pre-grasp was checked with."""
        request = ChangeGraspingMode.Request(mode=GraspingMode(mode=ROBOTIQ_MODES[mode]))
        if not self.calls.service(self.grasping_mode, request, self.timeout).success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"gripper: mode {mode} refused")

    def open(self) -> None:
        self._command(OPEN_POSITION, 0.0)

    def close(self, effort: float) -> bool:
        """Whether a finger stopped on something, from the hand's first status published after the close."""
        self._command(CLOSED_POSITION, effort)
        self.closed = time.time_ns()  # what is published from now on shows the hand closed (see sensors.py)
        status = self.sensors.hand_status_published_after(self.closed, self.timeout)
        if status is None:
            raise NodeTimeout(f"no {self.namespace}/gripper/status after closing within {self.timeout:g} s")
        return fingers_closing_on_something(status) > 0

    def _command(self, position: float, effort: float) -> None:
        """control_msgs/GripperCommand, normalised: 0 open .. 1 closed, effort 0..1 of the grip force range."""
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = float(position), float(effort)
        try:
            self.calls.action(self.gripper, goal, self.timeout)
        except Rejected as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"gripper: {e}") from None
