"""The sim's arm controller: control_msgs/FollowJointTrajectory on arm_controller/follow_joint_trajectory, as
a Fetch's, and cassl_msgs/ExecuteTrajectory on guarded_move (a motion that stops on the hand's contact), both
over the arm driver (drivers/arm.py): goals in, feedback and results out."""

from __future__ import annotations

import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node

from cassl_base import description as rd
from cassl_base.actions import RESULT_TIMEOUT
from cassl_base.ros_time import time_msg
from cassl_msgs.action import ExecuteTrajectory
from cassl_sim.drivers.arm import (
    CANCELED,
    COLLISION,
    DONE,
    INVALID,
    INVALID_JOINTS,
    TRACKING,
    TRACKING_TOLERANCE,
    ArmDriver,
    ArmOutcome,
    Report,
)
from cassl_sim.handlers.shared_world import SharedWorld
from control_msgs.action import FollowJointTrajectory


class ArmController:
    """The arm's actions over the shared world; guarded_move only with the sim's own services (on a real arm
    the guarded_move node serves it)."""

    def __init__(self, node: Node, shared: SharedWorld, group, guarded: bool) -> None:
        self.shared, self.driver = shared, ArmDriver(shared)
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
        result.final_state, result.touched = outcome.final_state, list(outcome.touched)
        return self._finish(handle, outcome, result)

    def _run_arm(self, handle, trajectory, stop_on_contact: bool, goal_tolerance: list[float],
                 report: Report) -> ArmOutcome:
        return self.driver.follow(trajectory, stop_on_contact, goal_tolerance, report,
                                  lambda: handle.is_cancel_requested)

    @staticmethod
    def _finish(handle, outcome: ArmOutcome, result):
        if outcome.kind == CANCELED:
            handle.canceled()
        elif outcome.kind == DONE:
            handle.succeed()
        else:
            handle.abort()
        return result
