"""The sim's gripper driver: the Robotiq 3-finger driver's interfaces over the hand driver (drivers/hand.py):
control_msgs/GripperCommand on gripper/gripper_cmd, robotiq_3f_interfaces ChangeGraspingMode and Status."""

from __future__ import annotations

from rclpy.action import ActionServer, GoalResponse
from rclpy.node import Node

from cassl_base.actions import RESULT_TIMEOUT
from cassl_base.hand import CLOSED_POSITION, MODES_OF_ROBOTIQ, force_of, validate_gripper_command
from cassl_sim.drivers.hand import HandDriver
from cassl_sim.handlers.shared_world import SharedWorld
from control_msgs.action import GripperCommand
from robotiq_3f_interfaces.msg import Status
from robotiq_3f_interfaces.srv import ChangeGraspingMode


class GripperDriver:
    """The hand's action, mode service and status over the shared world; the node publishes the status with
    the joint states (`hand_status`)."""

    def __init__(self, node: Node, shared: SharedWorld, group) -> None:
        self.node, self.shared, self.driver = node, shared, HandDriver(shared)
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
        self.driver.set_mode(mode)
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
        effort = command.max_effort if closing else 0.0

        def feedback() -> None:
            handle.publish_feedback(self._gripper_state(GripperCommand.Feedback(), effort, closing))
        if closing:
            self.driver.close(force_of(command.max_effort), feedback)
        else:
            self.driver.open(feedback)
        result = self._gripper_state(GripperCommand.Result(), effort, closing)
        handle.succeed()
        return result

    def _gripper_state(self, msg, effort: float, closing: bool):
        """A GripperCommand result or feedback of the hand now."""
        state = self.driver.state(effort, closing)
        msg.position, msg.effort, msg.stalled, msg.reached_goal = (state.position, state.effort, state.stalled,
                                                                   state.reached_goal)
        return msg

    def hand_status(self) -> Status:
        """The hand's status now (under the lock)."""
        return self.driver.status()
