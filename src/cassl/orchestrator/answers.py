"""What a robot's interfaces answer, in the trial's terms (ROS-free: messages pass through as data), shared by the
graph's clients and the in-process robot: the policy's request and answer, the planner's answer as a trajectory
or a failed trial, the placement step's objects, how an arm motion ended as an outcome, a finger stopped on
something, the scene judge."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose
from sensor_msgs.msg import JointState

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator.failures import TrialFailed
from cassl.orchestrator.trial import Decision, Seen
from cassl_base import description as rd
from cassl_base.camera import Camera, Intrinsics
from cassl_base.codes import PolicyMode
from cassl_base.judge import JudgeConfig, Verdict, judge, moved_share, object_mask
from cassl_base.motion import LIFT_HEIGHT
from cassl_learner import samplers
from cassl_learner.controls import values_of
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import GetGraspPolicy, PlanArm
from cassl_planner.joint_trajectory import Trajectory, trajectory_of
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status

PLAN_OUTCOMES = {PlanArm.Request.RESULT_UNREACHABLE: GraspTrial.OUTCOME_UNREACHABLE,
                 PlanArm.Request.RESULT_GOAL_IN_COLLISION: GraspTrial.OUTCOME_COLLISION,
                 PlanArm.Request.RESULT_NO_PLAN: GraspTrial.OUTCOME_PLAN_FAILED,
                 PlanArm.Request.RESULT_INVALID_REQUEST: GraspTrial.OUTCOME_ERROR}
ARM_OK, ARM_COLLISION, ARM_OFF_GOAL, ARM_ERROR = "ok", "collision", "off goal", "error"  # how an arm motion ended


def grasp_request(trial: PlannedTrial, sampling: Sampling, seen: Seen) -> GetGraspPolicy.Request:
    """The policy request of a trial's target."""
    return GetGraspPolicy.Request(image=seen.rgb, object=seen.target, mode=int(PolicyMode[sampling.mode.upper()]),
                                  stage_dimension=sampling.stage_dimension, learned_dimensions=list(sampling.learned),
                                  epsilon=sampling.epsilon, seed=trial.seed)


def decision_of(response: GetGraspPolicy.Response) -> Decision:
    """The policy's answer as the trial's decision."""
    c = response.controls
    choice = samplers.Choice(np.asarray(c.bins, dtype=np.int64), values_of(c),
                             np.asarray(response.sampling_rules, dtype=np.uint8))
    return Decision(choice, (response.patch_x, response.patch_y), response.model_id, tuple(response.probabilities))


def planned(response: PlanArm.Response) -> Trajectory:
    """The planner's path to the pre-grasp; TrialFailed with the planner's reason when it found none."""
    if response.result != PlanArm.Request.RESULT_OK:
        raise TrialFailed(PLAN_OUTCOMES.get(response.result, GraspTrial.OUTCOME_ERROR),
                          f"planning the pre-grasp: {response.message}")
    return trajectory_of(response.trajectory)


def arm_positions(state: JointState) -> np.ndarray:
    """The 7 arm joints of a joint state, in ARM_JOINTS order."""
    names = list(state.name)
    return np.array([state.position[names.index(j)] for j in rd.ARM_JOINTS])


def check_placed(asked: list[str], answered: list[str]) -> None:
    """The placement step's answer must be for the objects asked for (none: an empty table)."""
    if list(answered) != list(asked):
        raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"placement: asked for {', '.join(asked) or 'an empty table'}, "
                                                    f"the answer is for {', '.join(answered) or 'an empty table'}")


def check_motion(code: str, message: str, what: str, may_stop: bool) -> None:
    """An arm that hits something is a collision; a motion that ends off its goal is an error unless it may stop
    (the approach on contact, the lift under a load)."""
    if code == ARM_COLLISION:
        raise TrialFailed(GraspTrial.OUTCOME_COLLISION, f"{message} {what}")
    if code == ARM_ERROR or (code == ARM_OFF_GOAL and not may_stop):
        raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"arm {what}: {message}")


def fingers_closing_on_something(status: Status) -> int:
    """How many fingers the hand's status calls stopped on an object while closing."""
    closing = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
    return sum(getattr(status, f"finger_{f}_object_detection").status == closing for f in rd.FINGERS)


def sensed(status: Status, seen: Seen, depth_after: np.ndarray, camera: tuple[Intrinsics, np.ndarray, np.ndarray],
           config: JudgeConfig = JudgeConfig()) -> Verdict:
    """The sensed judge's verdict: the fingers the hand's status calls stopped on something while closing, and the
    share of the target's pixels (its box's, standing above the table in the detection's depth) that read another
    depth after the lift; `camera` the head camera's intrinsics, position and rotation in base_link."""
    intr, position, rotation = camera
    obj, box = seen.target, seen.target.bbox
    mask = object_mask(seen.depth, (box.x_offset, box.y_offset, box.width, box.height),
                       Camera(intr.fx, intr.fy, intr.cx, intr.cy, position, rotation), obj.table_height, config)
    return judge(fingers_closing_on_something(status), moved_share(mask, seen.depth, depth_after, config), config)


def risen(placed: Pose, poses: list[Pose]) -> tuple[bool, str]:
    """The scene judge: the object rose at least half the lift (from the poses of what lies in the scene)."""
    rise = max((p.position.z for p in poses), default=placed.position.z) - placed.position.z
    return rise >= LIFT_HEIGHT / 2, f"object lost during lift (rose {100 * rise:.1f} cm)"
