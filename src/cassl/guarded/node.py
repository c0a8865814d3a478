"""`guarded_move`: the guarded approach on a real arm, serving cassl_msgs/ExecuteTrajectory from the arm
controller's control_msgs/FollowJointTrajectory and a wrist force sensor's geometry_msgs/WrenchStamped.

A goal's trajectory goes to the arm controller as it is; with stop_on_contact, the goal is canceled as soon
as the wrist force has changed by contact_force since the start (cassl.guarded.contact), and the result says
"stopped on contact", with "table" in `touched` when the open fingertips are within table_margin above
table_height. The controller's errors map to ExecuteTrajectory's: PATH_TOLERANCE_VIOLATED is a collision,
GOAL_TOLERANCE_VIOLATED a tracking error, any other an invalid trajectory. In simulation, sim_world serves
guarded_move itself (stopping on the physics step of the contact) unless its sim_services are off; then
this node runs against the sim's arm and wrist_wrench as it would against a Fetch's.
Parameters: arm_action, contact_force [N], baseline_samples, table_margin [m], table_height [m] (measure
yours), result_timeout [s].
"""

from __future__ import annotations

import threading

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from sensor_msgs.msg import JointState

from cassl.guarded.contact import ContactConfig, ContactWatch, on_table
from cassl.orchestrator.calls import SafeActionClient, wait_future
from cassl_base import description as rd
from cassl_base.actions import RESULT_TIMEOUT
from cassl_base.errors import ConfigError
from cassl_base.workcell import TABLE_HEIGHT
from cassl_msgs.action import ExecuteTrajectory
from cassl_planner.chain import tcp_chain
from control_msgs.action import FollowJointTrajectory

_FJT, _ET = FollowJointTrajectory.Result, ExecuteTrajectory.Goal
ERRORS = {_FJT.SUCCESSFUL: _ET.ERROR_NONE, _FJT.PATH_TOLERANCE_VIOLATED: _ET.ERROR_COLLISION,
          _FJT.GOAL_TOLERANCE_VIOLATED: _ET.ERROR_TRACKING}  # any other: ERROR_INVALID_TRAJECTORY
POLL = 0.005  # s between checks of the contact while the arm moves


class GuardedMoveNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("guarded_move", **kwargs)
        p = self.declare_parameter
        self.config = ContactConfig(float(p("contact_force", 15.0).value), int(p("baseline_samples", 3).value),
                                    float(p("table_margin", 0.01).value))
        self.table_height = float(p("table_height", TABLE_HEIGHT).value)
        self.result_timeout = float(p("result_timeout", 60.0).value)
        arm_action = str(p("arm_action", "arm_controller/follow_joint_trajectory").value)
        if error := self.config.check() or ("" if self.result_timeout > 0 else "result_timeout > 0"):
            raise ConfigError(f"guarded_move: {error}")
        self.chain = tcp_chain()
        self.lock = threading.Lock()
        self.watch: ContactWatch | None = None
        self.touched = threading.Event()
        self.joints: JointState | None = None
        group = ReentrantCallbackGroup()
        self.arm = SafeActionClient(self, FollowJointTrajectory, arm_action, callback_group=group)
        self.create_subscription(WrenchStamped, "wrist_wrench", self._on_wrench, 10, callback_group=group)
        self.create_subscription(JointState, "joint_states", self._on_joints, 10, callback_group=group)
        self.server = ActionServer(self, ExecuteTrajectory, "guarded_move", self._execute,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT, callback_group=group,
                                   result_timeout=RESULT_TIMEOUT)
        self.get_logger().info(f"guarded_move up: {arm_action}, stops at {self.config.force:g} N on wrist_wrench")

    def _on_wrench(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force
        with self.lock:
            if self.watch is not None and self.watch.update((f.x, f.y, f.z)):
                self.touched.set()

    def _on_joints(self, msg: JointState) -> None:
        if all(j in msg.name for j in rd.ARM_JOINTS):
            self.joints = msg

    def _execute(self, handle):
        goal, result = handle.request, ExecuteTrajectory.Result()
        with self.lock:
            self.watch = ContactWatch(self.config) if goal.stop_on_contact else None
            self.touched.clear()
        try:
            outcome = self._follow(goal.trajectory, handle)
        finally:
            with self.lock:
                self.watch = None
        result.error_code, result.message, stopped = outcome
        result.contact = stopped
        if self.joints is not None:
            result.final_state = self.joints
            if stopped:
                names = list(self.joints.name)
                q = np.array([self.joints.position[names.index(j)] for j in rd.ARM_JOINTS])
                position, rotation = self.chain.pose(q)
                result.touched = ["table"] if on_table(position, rotation[:, 0], self.table_height, self.config) else []
        if result.message == "canceled":
            handle.canceled()
        elif result.error_code == ExecuteTrajectory.Goal.ERROR_NONE:
            handle.succeed()
        else:
            handle.abort()
        return result

    def _follow(self, trajectory, handle) -> tuple[int, str, bool]:
        """Send the trajectory to the arm and watch it; (error code, message, stopped on contact)."""
        if not self.arm.wait_for_server(timeout_sec=5.0):
            return ExecuteTrajectory.Goal.ERROR_INVALID_TRAJECTORY, "the arm controller is not up", False
        sent = self.arm.send_goal_async(FollowJointTrajectory.Goal(trajectory=trajectory))
        if not wait_future(sent, 10.0) or not sent.result().accepted:
            return ExecuteTrajectory.Goal.ERROR_INVALID_TRAJECTORY, "the arm controller rejected the goal", False
        arm_goal = sent.result()
        done = arm_goal.get_result_async()
        stopped = canceled = False
        while not done.done():
            if self.touched.wait(POLL) and not stopped:
                stopped = True
                arm_goal.cancel_goal_async()
            if handle.is_cancel_requested and not canceled:
                canceled = True
                arm_goal.cancel_goal_async()
        if not wait_future(done, self.result_timeout):
            return ExecuteTrajectory.Goal.ERROR_TRACKING, "the arm controller sent no result", stopped
        answer = done.result()
        code = answer.result.error_code
        if canceled:
            return ExecuteTrajectory.Goal.ERROR_NONE, "canceled", stopped
        if stopped and code != _FJT.PATH_TOLERANCE_VIOLATED:  # canceled, or blocked off its goal by the contact
            return ExecuteTrajectory.Goal.ERROR_NONE, "stopped on contact", True
        return ERRORS.get(code, ExecuteTrajectory.Goal.ERROR_INVALID_TRAJECTORY), \
            answer.result.error_string or "done", stopped

