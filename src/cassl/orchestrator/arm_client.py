"""ArmClient: one robot's arm in the graph: the planner's /planner/plan, and motions on the arm controller's
follow_joint_trajectory (control_msgs) or on guarded_move, which stops on contact; their result codes become
the trial's outcomes."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node
from sensor_msgs.msg import JointState

from cassl.orchestrator import records
from cassl.orchestrator.answers import (
    ARM_COLLISION,
    ARM_ERROR,
    ARM_OFF_GOAL,
    ARM_OK,
    arm_positions,
    check_motion,
    planned,
)
from cassl.orchestrator.calls import Caller, SafeActionClient
from cassl.orchestrator.failures import Rejected, TrialFailed
from cassl.orchestrator.hand_client import HandClient
from cassl.orchestrator.trial import Moved, Seen
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import PlanArm
from cassl_planner.joint_trajectory import Trajectory, trajectory_msg
from control_msgs.action import FollowJointTrajectory

_FJT = FollowJointTrajectory.Result
ARM_ERRORS = {_FJT.SUCCESSFUL: ARM_OK, _FJT.PATH_TOLERANCE_VIOLATED: ARM_COLLISION,
              _FJT.GOAL_TOLERANCE_VIOLATED: ARM_OFF_GOAL}  # any other FollowJointTrajectory code: ARM_ERROR
GUARDED_ERRORS = {ExecuteTrajectory.Goal.ERROR_NONE: ARM_OK, ExecuteTrajectory.Goal.ERROR_COLLISION: ARM_COLLISION,
                  ExecuteTrajectory.Goal.ERROR_TRACKING: ARM_OFF_GOAL}


class ArmClient:
    """Plans and moves one robot's arm (its nodes under `namespace`); the hand may open beside a motion."""

    def __init__(self, node: Node, namespace: str, group: CallbackGroup, calls: Caller, hand: HandClient,
                 plan_timeout: float, arm_timeout: float) -> None:
        self.namespace, self.calls, self.hand = namespace, calls, hand
        self.plan_timeout, self.arm_timeout = plan_timeout, arm_timeout
        self.planner = node.create_client(PlanArm, f"{namespace}/planner/plan", callback_group=group)
        self.arm = SafeActionClient(node, FollowJointTrajectory,
                                    f"{namespace}/arm_controller/follow_joint_trajectory", callback_group=group)
        self.guarded = SafeActionClient(node, ExecuteTrajectory, f"{namespace}/guarded_move", callback_group=group)
        self.beside = ThreadPoolExecutor(1, thread_name_prefix=f"gripper{namespace.replace('/', '_')}")
        self.moved = 0  # wall time [ns] the last motion's result came

    def ready(self) -> dict[str, bool]:
        ns = self.namespace
        return {f"{ns}/planner/plan": self.planner.service_is_ready(), f"{ns} arm action": self.arm.server_is_ready(),
                f"{ns} guarded_move action": self.guarded.server_is_ready()}

    def plan(self, start: JointState, position, quaternion, seen: Seen, seed: int) -> Trajectory:
        """A seeded search bounded by a count of collision checks: asking again gives the same answer."""
        goal = PoseStamped()
        goal.header.frame_id = records.BASE_FRAME
        goal.pose = records.pose(position, quaternion)
        request = PlanArm.Request(start=start, goal_pose=goal, obstacles=seen.detections,
                                  allowed_contacts=[str(seen.target.id)], seed=seed)
        return planned(self.calls.service(self.planner, request, self.plan_timeout))

    def move(self, trajectory: Trajectory, what: str, guarded: bool = False, may_stop: bool = False,
             open_hand: bool = False) -> Moved:
        """How the motion ended, as answers.check_motion judges it."""
        opening = self.beside.submit(self.hand.open) if open_hand else None
        try:
            msg = trajectory_msg(trajectory)
            if guarded:
                goal = ExecuteTrajectory.Goal(trajectory=msg, stop_on_contact=True)
                result = self._action(self.guarded, goal)
                code, message = GUARDED_ERRORS.get(result.error_code, ARM_ERROR), result.message
            else:
                result = self._action(self.arm, FollowJointTrajectory.Goal(trajectory=msg))
                code, message = ARM_ERRORS.get(result.error_code, ARM_ERROR), result.error_string
        finally:
            if opening is not None:
                opening.result()
        self.moved = time.time_ns()
        check_motion(code, message, what, may_stop)
        if guarded:
            return Moved(arm_positions(result.final_state), tuple(result.touched))
        return Moved(trajectory.positions[-1])

    def _action(self, client: SafeActionClient, goal):
        try:
            return self.calls.action(client, goal, self.arm_timeout)
        except Rejected as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, str(e)) from None
