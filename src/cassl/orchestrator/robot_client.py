"""RobotClient: the trial's Robot over one robot's nodes in the graph (docs/orchestrator.md has the table of
calls, timeouts and outcomes).

  reset, place    placement (sim_world, or a person: `cassl placement`) SceneCommand RESET / PLACE, and
                  perception /perception/learn_background on the first trial and after a detection other than
                  one object
  perceive        the first /perception/objects after the placement, with its frames
  choose          policy_server /policy/get_grasp
  plan            planner /planner/plan from the arm's joint state after the reset, seeded: a search bounded by
                  a count of collision checks, so asking again would give the same answer
  set_mode        gripper/change_grasping_mode (Robotiq's numbers)
  move            arm_controller/follow_joint_trajectory (control_msgs), or guarded_move, which stops on contact
  close           gripper/gripper_cmd (control_msgs GripperCommand) and the hand's status published after it
  held            `scene`: did the object rise (sim_world /sim/scene, the sim's truth); `sensed`: what a real
                  robot senses (cassl_base.judge: the hand's status and the depth where the object stood)

A robot's topics, services and actions live under its namespace (`/robot_i`, or the root for a graph of one
robot); the policy server is shared. Every call has its timeout per try and the profile's retries; a node that
never answers raises NodeTimeout.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator import records
from cassl.orchestrator.calls import Caller, SafeActionClient
from cassl.orchestrator.failures import NodeTimeout, Rejected, TrialFailed
from cassl.orchestrator.sensors import Sensors
from cassl.orchestrator.trial import Decision, Moved, Seen
from cassl_base import description as rd
from cassl_base.camera import Camera, Intrinsics
from cassl_base.codes import PolicyMode
from cassl_base.hand import CLOSED_POSITION, OPEN_POSITION, ROBOTIQ_MODES
from cassl_base.image_conversion import depth_metres
from cassl_base.judge import JudgeConfig, judge, moved_share, object_mask
from cassl_base.motion import LIFT_HEIGHT
from cassl_base.ros_time import time_msg, to_seconds
from cassl_learner import samplers
from cassl_learner.controls import values_of
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import DetectedObjects, GraspTrial
from cassl_msgs.srv import GetGraspPolicy, LearnBackground, LoadPolicy, PlanArm, SceneCommand
from cassl_planner.ik import ArmIK
from cassl_planner.joint_trajectory import Trajectory, trajectory_msg, trajectory_of
from control_msgs.action import FollowJointTrajectory, GripperCommand
from robotiq_3f_interfaces.msg import GraspingMode, ObjectDetectionStatus, Status
from robotiq_3f_interfaces.srv import ChangeGraspingMode

PLAN_OUTCOMES = {PlanArm.Request.RESULT_UNREACHABLE: GraspTrial.OUTCOME_UNREACHABLE,
                 PlanArm.Request.RESULT_GOAL_IN_COLLISION: GraspTrial.OUTCOME_COLLISION,
                 PlanArm.Request.RESULT_NO_PLAN: GraspTrial.OUTCOME_PLAN_FAILED,
                 PlanArm.Request.RESULT_INVALID_REQUEST: GraspTrial.OUTCOME_ERROR}
ARM_OK, ARM_COLLISION, ARM_OFF_GOAL, ARM_ERROR = "ok", "collision", "off goal", "error"  # how an arm motion ended
_FJT = FollowJointTrajectory.Result
ARM_ERRORS = {_FJT.SUCCESSFUL: ARM_OK, _FJT.PATH_TOLERANCE_VIOLATED: ARM_COLLISION,
              _FJT.GOAL_TOLERANCE_VIOLATED: ARM_OFF_GOAL}  # any other FollowJointTrajectory code: ARM_ERROR
GUARDED_ERRORS = {ExecuteTrajectory.Goal.ERROR_NONE: ARM_OK, ExecuteTrajectory.Goal.ERROR_COLLISION: ARM_COLLISION,
                  ExecuteTrajectory.Goal.ERROR_TRACKING: ARM_OFF_GOAL}
FRAME_QUEUE = 30  # camera images queued a stream: one dropped under load would change a trial's detection
STAMP_EPSILON = 1e-6  # s: a scene's first frame is stamped at its change's time or later
JUDGES = ("scene", "sensed")  # the sim's truth (the object rose), or what a real robot senses


@dataclass(frozen=True)
class Timeouts:
    """Seconds per try of each call (config/orchestrator.yaml); each is capped at the profile's trial timeout."""

    placement: float = 15.0  # not capped: a person may be placing
    learn_background: float = 15.0
    detection: float = 5.0
    policy: float = 10.0
    plan: float = 10.0
    arm: float = 30.0
    gripper: float = 10.0

    def capped(self, cap: float) -> "Timeouts":
        return Timeouts(**{k: v if k == "placement" else min(v, cap) for k, v in vars(self).items()})


def arm_positions(state: JointState) -> np.ndarray:
    """The 7 arm joints of a joint state, in ARM_JOINTS order."""
    names = list(state.name)
    return np.array([state.position[names.index(j)] for j in rd.ARM_JOINTS])


def decision_of(response: GetGraspPolicy.Response) -> Decision:
    c = response.controls
    choice = samplers.Choice(np.asarray(c.bins, dtype=np.int64),
                             values_of(c),
                             np.asarray(response.sampling_rules, dtype=np.uint8))
    return Decision(choice, (response.patch_x, response.patch_y), response.model_id,
                    tuple(response.probabilities))


class RobotClient:
    """The Robot of cassl.orchestrator.trial over one robot's nodes (under `namespace`); call from one worker
    thread while the node's executor spins elsewhere."""

    def __init__(self, node: Node, namespace: str, timeouts: Timeouts, calls: Caller, judge: str = "scene",
                 judge_config: JudgeConfig = JudgeConfig()) -> None:
        if judge not in JUDGES:
            raise ValueError(f"judge must be one of {', '.join(JUDGES)}, not {judge!r}")
        self.namespace, self.timeouts, self.calls = namespace, timeouts, calls
        self.judge, self.judge_config = judge, judge_config
        self.ik = ArmIK()
        self.sensors = Sensors()
        group = ReentrantCallbackGroup()
        images = QoSProfile(depth=FRAME_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        s, ns = self.sensors, namespace
        node.create_subscription(Image, f"{ns}/head_camera/rgb/image_raw", s.on_rgb, images, callback_group=group)
        node.create_subscription(Image, f"{ns}/head_camera/depth_registered/image_raw", s.on_depth, images,
                                 callback_group=group)  # two-argument callbacks get rclpy's MessageInfo
        node.create_subscription(CameraInfo, f"{ns}/head_camera/rgb/camera_info", s.on_info, images,
                                 callback_group=group)
        node.create_subscription(JointState, f"{ns}/joint_states", s.on_joints, 10, callback_group=group)
        node.create_subscription(Status, f"{ns}/gripper/status", s.on_hand_status, 10, callback_group=group)
        node.create_subscription(DetectedObjects, f"{ns}/perception/objects", s.on_detections, 10,
                                 callback_group=group)
        self.placement = node.create_client(SceneCommand, f"{ns}/placement", callback_group=group)
        self.scene = node.create_client(SceneCommand, f"{ns}/sim/scene", callback_group=group) if judge == "scene" \
            else None
        self.learn = node.create_client(LearnBackground, f"{ns}/perception/learn_background", callback_group=group)
        self.policy = node.create_client(GetGraspPolicy, "/policy/get_grasp", callback_group=group)
        self.load = node.create_client(LoadPolicy, "/policy/load", callback_group=group)
        self.planner = node.create_client(PlanArm, f"{ns}/planner/plan", callback_group=group)
        self.arm = SafeActionClient(node, FollowJointTrajectory, f"{ns}/arm_controller/follow_joint_trajectory",
                                    callback_group=group)
        self.guarded = SafeActionClient(node, ExecuteTrajectory, f"{ns}/guarded_move", callback_group=group)
        self.gripper = SafeActionClient(node, GripperCommand, f"{ns}/gripper/gripper_cmd", callback_group=group)
        self.grasping_mode = node.create_client(ChangeGraspingMode, f"{ns}/gripper/change_grasping_mode",
                                                callback_group=group)
        self.hand = ThreadPoolExecutor(1, thread_name_prefix=f"gripper{ns.replace('/', '_')}")  # beside the arm
        self.camera_position, self.camera_rotation = rd.camera_pose()
        self.background_stale = True  # learned on the first trial, and again after a detection other than one object
        self._closed = self._moved = 0  # wall time [ns] the close's and the last motion's results came

    # ---- the graph ----------------------------------------------------------------------------------------
    def ready(self) -> dict[str, bool]:
        """Whether each service, action and stream this robot's trials use is up, by name."""
        ns, s = self.namespace, self.sensors
        return {"/policy/get_grasp": self.policy.service_is_ready(), "/policy/load": self.load.service_is_ready(),
                f"{ns}/placement": self.placement.service_is_ready(),
                **({f"{ns}/sim/scene": self.scene.service_is_ready()} if self.scene else {}),
                f"{ns}/perception/learn_background": self.learn.service_is_ready(),
                f"{ns}/planner/plan": self.planner.service_is_ready(), f"{ns} arm action": self.arm.server_is_ready(),
                f"{ns} guarded_move action": self.guarded.server_is_ready(),
                f"{ns} gripper action": self.gripper.server_is_ready(),
                f"{ns}/gripper/change_grasping_mode": self.grasping_mode.service_is_ready(),
                f"{ns}/joint_states": s.joints is not None,
                f"{ns} camera_info": s.info is not None,
                f"{ns} camera images": bool(s.rgb) and bool(s.depth)}  # not only the small messages: over a
        # slow link (TLS between hosts) the images can start to flow seconds after everything else

    def streams_current(self) -> dict[str, bool]:
        """After a respawn: a camera frame, and perception's detections of a frame of the camera as it is now
        (until perception has seen one, the frames it keeps can be the old sim's, stamped later than the new
        sim's reset, and would be learned)."""
        return {"a camera frame": bool(self.sensors.rgb),
                "perception of the new frames": self.sensors.perception_current()}

    def forget(self) -> None:
        """After a respawn: forget the streams of before (a new sim's clock starts again) and learn the
        background again."""
        self.sensors.forget()
        self.background_stale = True

    def load_policy(self, checkpoint: Path) -> None:
        request = LoadPolicy.Request(checkpoint=str(Path(checkpoint).resolve()))
        response = self.calls.service(self.load, request, self.timeouts.policy)
        if not response.success:
            raise RuntimeError(f"policy_server could not load {checkpoint}: {response.message}")

    def clock(self) -> float:
        """The robot's clock: the newest stamp of its joint states and camera frames [s]."""
        return self.sensors.clock

    # ---- the trial's Robot --------------------------------------------------------------------------------
    def reset(self) -> float:
        reset = self._place(SceneCommand.Request(command=SceneCommand.Request.RESET))
        reset_at = to_seconds(reset.stamp)
        if self.background_stale:  # perception learns the empty table from the reset's first frames: the same
            request = LearnBackground.Request(after=time_msg(reset_at - STAMP_EPSILON))  # frames wherever learned
            learned = self.calls.service(self.learn, request, self.timeouts.learn_background)
            if not learned.success:
                raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"perception: {learned.message}")
            self.background_stale = False
        return reset_at

    def place(self, object_id: str, seed: int, pose: Pose | None) -> tuple[Pose | None, float]:
        request = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=[object_id], seed=seed,
                                       poses=[pose] if pose is not None else [])
        placed = self._place(request)  # the new scene's first frame may arrive before this answer
        return (placed.poses[0] if placed.poses else None), to_seconds(placed.stamp)

    def _place(self, request: SceneCommand.Request) -> SceneCommand.Response:
        """The placement step, answered by the sim or a person; an answer for other objects than asked is an
        error."""
        response = self.calls.service(self.placement, request, self.timeouts.placement)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"placement: {response.message}")
        if list(response.object_ids) != list(request.object_ids):
            asked, answered = ", ".join(request.object_ids) or "an empty table", ", ".join(response.object_ids)
            raise TrialFailed(GraspTrial.OUTCOME_ERROR,
                              f"placement: asked for {asked}, the answer is for {answered or 'an empty table'}")
        return response

    def perceive(self, after: float) -> Seen:
        timeout = self.timeouts.detection
        seen = self.sensors.detection_after(after - STAMP_EPSILON, timeout)
        self.background_stale = seen is None or len(seen[0].objects) != 1
        if seen is None:
            raise TrialFailed(GraspTrial.OUTCOME_NO_DETECTION, f"no object detected within {timeout:g} s")
        detections, rgb, depth = seen
        return Seen(detections, rgb, depth_metres(depth))

    def choose(self, trial: PlannedTrial, sampling: Sampling, seen: Seen) -> Decision:
        mode = PolicyMode[sampling.mode.upper()]
        request = GetGraspPolicy.Request(image=seen.rgb, object=seen.target, mode=int(mode),
                                         stage_dimension=sampling.stage_dimension,
                                         learned_dimensions=list(sampling.learned), epsilon=sampling.epsilon,
                                         seed=trial.seed)
        response = self.calls.service(self.policy, request, self.timeouts.policy)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"policy: {response.message}")
        return decision_of(response)

    def camera(self) -> tuple[Intrinsics, np.ndarray, np.ndarray]:
        info = self.sensors.info
        intr = Intrinsics() if info is None else Intrinsics(info.width, info.height, info.k[0], info.k[4],
                                                             info.k[2], info.k[5])
        return intr, self.camera_position, self.camera_rotation

    def plan(self, after: float, position, quaternion, seen: Seen, seed: int) -> Trajectory:
        start = self.sensors.joints_after(after - STAMP_EPSILON, self.timeouts.detection)  # the arm after the reset
        if start is None:
            raise NodeTimeout(f"no {self.namespace}/joint_states after the reset within {self.timeouts.detection:g} s")
        goal = PoseStamped()
        goal.header.frame_id = records.BASE_FRAME
        goal.pose = records.pose(position, quaternion)
        request = PlanArm.Request(start=start, goal_pose=goal, obstacles=seen.detections,
                                  allowed_contacts=[str(seen.target.id)], seed=seed)
        response = self.calls.service(self.planner, request, self.timeouts.plan)
        if response.result != PlanArm.Request.RESULT_OK:
            raise TrialFailed(PLAN_OUTCOMES.get(response.result, GraspTrial.OUTCOME_ERROR),
                              f"planning the pre-grasp: {response.message}")
        return trajectory_of(response.trajectory)

    def set_mode(self, mode: int) -> None:
        """Set before the arm moves, not beside it (a Robotiq hand re-opens on a mode change): in the sim the
        order of the two decided which spread a kinematic move to the pre-grasp was checked with."""
        request = ChangeGraspingMode.Request(mode=GraspingMode(mode=ROBOTIQ_MODES[mode]))
        if not self.calls.service(self.grasping_mode, request, self.timeouts.gripper).success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"gripper: mode {mode} refused")

    def move(self, trajectory: Trajectory, what: str, guarded: bool = False, may_stop: bool = False,
             open_hand: bool = False) -> Moved:
        """An arm that hits something is a collision; a motion that ends off its goal is an error unless it may
        stop (the approach on contact, the lift under a load)."""
        opening = self.hand.submit(self._gripper, OPEN_POSITION, 0.0) if open_hand else None
        try:
            msg = trajectory_msg(trajectory)
            if guarded:
                goal = ExecuteTrajectory.Goal(trajectory=msg, stop_on_contact=True)
                result = self._action(self.guarded, goal, self.timeouts.arm, "")
                code, message = GUARDED_ERRORS.get(result.error_code, ARM_ERROR), result.message
            else:
                result = self._action(self.arm, FollowJointTrajectory.Goal(trajectory=msg), self.timeouts.arm, "")
                code, message = ARM_ERRORS.get(result.error_code, ARM_ERROR), result.error_string
        finally:
            if opening is not None:
                opening.result()
        self._moved = time.time_ns()
        if code == ARM_COLLISION:
            raise TrialFailed(GraspTrial.OUTCOME_COLLISION, f"{message} {what}")
        if code == ARM_ERROR or (code == ARM_OFF_GOAL and not may_stop):
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"arm {what}: {message}")
        if guarded:
            return Moved(arm_positions(result.final_state), tuple(result.touched))
        return Moved(trajectory.positions[-1])

    def close(self, effort: float) -> bool:
        self._gripper(CLOSED_POSITION, effort)
        self._closed = time.time_ns()  # what is published from now on shows the hand closed (see sensors.py)
        status = self.sensors.hand_status_published_after(self._closed, self.timeouts.gripper)
        if status is None:
            raise NodeTimeout(f"no {self.namespace}/gripper/status after closing within {self.timeouts.gripper:g} s")
        return _fingers_closing_on_something(status) > 0

    def arm_after_close(self) -> np.ndarray:
        state = self.sensors.joints_published_after(self._closed, self.timeouts.detection)
        if state is None:
            raise NodeTimeout(f"no {self.namespace}/joint_states after closing within {self.timeouts.detection:g} s")
        return arm_positions(state)

    def held(self, placed: Pose, seen: Seen) -> tuple[bool, str]:
        if self.judge == "scene":
            rise = self._object_rise(placed.position.z)
            return rise >= LIFT_HEIGHT / 2, f"object lost during lift (rose {100 * rise:.1f} cm)"
        verdict = self._sensed_verdict(seen)
        return verdict.success, f"object lost during lift: {verdict.detail}"

    # ---- calls --------------------------------------------------------------------------------------------
    def _action(self, client, goal, timeout: float, what: str):
        try:
            return self.calls.action(client, goal, timeout)
        except Rejected as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"{what}{e}") from None

    def _gripper(self, position: float, effort: float):
        """control_msgs/GripperCommand, normalised: 0 open .. 1 closed, effort 0..1 of the grip force range."""
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = float(position), float(effort)
        return self._action(self.gripper, goal, self.timeouts.gripper, "gripper: ")

    def _object_rise(self, placed_z: float) -> float:
        """The `scene` judge: how far the object rose [m], from the sim's scene (a PLACE of no object answers
        with the poses of what is there)."""
        scene = self.calls.service(self.scene, SceneCommand.Request(command=SceneCommand.Request.PLACE),
                                   self.timeouts.placement)
        if not scene.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"sim scene: {scene.message}")
        return max((p.position.z for p in scene.poses), default=placed_z) - placed_z

    def _sensed_verdict(self, seen: Seen):
        """The `sensed` judge (cassl_base.judge) after the hold: the fingers the hand's status calls stopped
        on something, and how much of the object's place on the table reads another depth in a frame; both
        published after the lift's result came."""
        t = self.timeouts
        status = self.sensors.hand_status_published_after(self._moved, t.gripper)
        after = self.sensors.depth_published_after(self._moved, t.detection)
        if status is None or after is None:
            raise NodeTimeout(f"no {self.namespace}/gripper/status or depth frame after the lift within "
                              f"{max(t.gripper, t.detection):g} s")
        intr = self.camera()[0]
        camera = Camera(intr.fx, intr.fy, intr.cx, intr.cy, self.camera_position, self.camera_rotation)
        obj = seen.target
        box = obj.bbox
        mask = object_mask(seen.depth, (box.x_offset, box.y_offset, box.width, box.height), camera,
                           obj.table_height, self.judge_config)
        return judge(_fingers_closing_on_something(status),
                     moved_share(mask, seen.depth, depth_metres(after), self.judge_config), self.judge_config)


def _fingers_closing_on_something(status: Status) -> int:
    closing = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
    return sum(getattr(status, f"finger_{f}_object_detection").status == closing for f in rd.FINGERS)

