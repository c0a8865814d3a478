"""GraphExecutor: Algorithm 1's TrialExecutor over the graph's services and actions.

One trial, node by node (docs/orchestrator.md has the table, with timeouts and outcomes):
  placement RESET (sim_world, or a person: `cassl placement`) -> perception /perception/learn_background (on
  the first trial, and after a detection other than one object) -> placement PLACE (the planned object) ->
  the first /perception/objects after the placement
  -> controls (the design row, or policy_server /policy/get_grasp) -> grasp poses (cassl_planner.grasp) ->
  planner /planner/plan to the pre-grasp (seeded with the trial's seed) -> there on the arm's
  arm_controller/follow_joint_trajectory (control_msgs), while the gripper opens in the controls' mode -> the
  straight approach (IK along the line) on guarded_move, which stops on contact, and a back-off when it
  stopped on the table -> gripper action CLOSE -> the straight lift and a hold -> the judge: `scene`, did the
  object rise (sim_world /sim/scene, the sim's truth), or `sensed`, what a real robot senses
  (cassl.robot.judge: the hand's status and the depth where the object stood) -> the GraspTrial on
  /cassl/trials.
Every failure ends the trial with its outcome; the record is published all the same. A robot's topics,
services and actions live under its namespace (`/robot_i`, or the root for a graph of one robot); the
policy server and /cassl/trials are shared.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from cassl.experiment.steps import Sampling
from cassl.experiment.plan import PlannedTrial
from cassl.experiment.profile import Profile
from cassl.image_conversion import depth_metres
from cassl.orchestrator import records
from cassl.orchestrator.calls import Caller, NodeTimeout, Rejected, SafeActionClient
from cassl.orchestrator.respawns import RespawnLog
from cassl.orchestrator.sensors import Sensors
from cassl.perception.geometry import Camera
from cassl.robot import description as rd
from cassl.robot.camera import Intrinsics
from cassl.robot.hand import CLOSED_POSITION, OPEN_POSITION, ROBOTIQ_MODES, effort_of
from cassl.robot.judge import JudgeConfig, judge, moved_share, object_mask
from cassl.robot.motion import APPROACH_SPEED, HOLD_TIME, LIFT_HEIGHT, LIFT_SPEED, TABLE_BACKOFF
from cassl.robot.workcell import canonical_yaw, WORKSPACE
from cassl.ros_time import duration_msg, time_msg, to_seconds
from cassl_learner import samplers
from cassl_learner.datasets import TrialRecord, record_from_message
from control_msgs.action import FollowJointTrajectory, GripperCommand
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import DetectedObject, DetectedObjects, GraspTrial
from cassl_msgs.srv import GetGraspPolicy, LearnBackground, LoadPolicy, PlanArm, SceneCommand
from cassl_planner.chain import tcp_chain
from cassl_planner.grasp import grasp_poses_at_pixel
from cassl_planner.ik import ArmIK, line_waypoints
from robotiq_3f_interfaces.msg import GraspingMode, ObjectDetectionStatus, Status
from robotiq_3f_interfaces.srv import ChangeGraspingMode

POLICY_MODES = {"cassl_stage": GetGraspPolicy.Request.MODE_CASSL_STAGE, "greedy": GetGraspPolicy.Request.MODE_GREEDY,
                "epsilon_greedy": GetGraspPolicy.Request.MODE_EPSILON_GREEDY, "random": GetGraspPolicy.Request.MODE_RANDOM}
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
BASE_FRAME = "base_link"
LINE_STEPS = 6  # IK waypoints along the approach and the lift
JOINT_SPEED_SHARE = 0.9  # of each joint's velocity limit, at most, on the straight lines
SHOULDER_LIFT = 0.3  # rad the shoulder rises when no straight lift exists (as cassl_sim.trial)
_TCP_CHAIN = tcp_chain()
FRAME_QUEUE = 30  # camera images queued a stream: one dropped under load would change a trial's detection
STAMP_EPSILON = 1e-6  # s: a scene's first frame is stamped at its change's time or later
PLACE_CENTRE = (sum(WORKSPACE[0]) / 2, sum(WORKSPACE[1]) / 2)  # canonical placements, base_link [m]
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


class TrialFailed(Exception):
    """A trial ended early with this GraspTrial.OUTCOME_* and reason."""

    def __init__(self, outcome: int, detail: str) -> None:
        super().__init__(detail)
        self.outcome, self.detail = outcome, detail


def arm_positions(state: JointState) -> np.ndarray:
    """The 7 arm joints of a joint state, in ARM_JOINTS order."""
    names = list(state.name)
    return np.array([state.position[names.index(j)] for j in rd.ARM_JOINTS])


def wait_until_up(missing: Callable[[], list[str]], timeout: float, what: str) -> None:
    """Poll until missing() names nothing; RuntimeError `what`, naming what is still missing, after `timeout` s."""
    deadline = time.monotonic() + timeout
    while gone := missing():
        if time.monotonic() > deadline:
            raise RuntimeError(f"{what}: no {', '.join(gone)}")
        time.sleep(0.1)


def plan_seed(trial: PlannedTrial) -> int:
    """The planner seed of a trial (> 0: PlanArm's seed 0 means unseeded)."""
    return trial.seed % (2 ** 32 - 1) + 1


def line_trajectory(waypoints: np.ndarray, speed: float) -> JointTrajectory:
    """Waypoints of a straight TCP line timed for `speed` m/s of the TCP, slower where a joint would exceed
    JOINT_SPEED_SHARE of its velocity limit; the first point (t = 0) is where the arm is."""
    wp = np.asarray(waypoints, dtype=float)
    tips = np.array([_TCP_CHAIN.pose(q)[0] for q in wp])
    limits = np.asarray(rd.ARM_VELOCITY) * JOINT_SPEED_SHARE
    segments = [max(float(np.linalg.norm(b - a)) / speed, float(np.max(np.abs(qb - qa) / limits)), 1e-3)
                for a, b, qa, qb in zip(tips[:-1], tips[1:], wp[:-1], wp[1:])]
    times = np.concatenate([[0.0], np.cumsum(segments)])
    points = [JointTrajectoryPoint(positions=[float(v) for v in q], time_from_start=duration_msg(float(t)))
              for t, q in zip(times, wp)]
    return JointTrajectory(joint_names=list(rd.ARM_JOINTS), points=points)


class GraphExecutor:
    """Runs planned trials on one robot of the graph (its nodes under `namespace`) and publishes their
    records with `publish` (GraspTrial -> None); call from one worker thread."""

    def __init__(self, node: Node, profile: Profile, session: str, timeouts: Timeouts, publish,
                 replan_budget: float = 0.0, namespace: str = "", respawns: RespawnLog | None = None,
                 startup_timeout: float = 120.0, judge: str = "scene",
                 judge_config: JudgeConfig = JudgeConfig()) -> None:
        if judge not in JUDGES:
            raise ValueError(f"judge must be one of {', '.join(JUDGES)}, not {judge!r}")
        self.session, self.replan_budget, self.robot = session, replan_budget, namespace
        self.judge, self.judge_config = judge, judge_config
        self.respawns, self.startup_timeout = respawns, startup_timeout
        self.seen = respawns.count() if respawns else 0  # respawn-log lines already dealt with
        self.checkpoint: Path | None = None  # the policy's current model, loaded again after a respawn
        self.publish = publish
        self.log = node.get_logger()
        self.timeouts = timeouts.capped(profile.trial_timeout_s)
        self.calls = Caller(profile.trial_timeout_s, profile.retries, lambda: bool(self._crashed()))
        self.ik = ArmIK(_TCP_CHAIN)
        self.sensors = Sensors()
        group = ReentrantCallbackGroup()
        images = QoSProfile(depth=FRAME_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        s = self.sensors
        ns = namespace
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

    # ---- TrialExecutor ------------------------------------------------------------------------------------
    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        self.checkpoint = Path(checkpoint)
        request = LoadPolicy.Request(checkpoint=str(Path(checkpoint).resolve()))
        while True:
            try:
                response = self.calls.service(self.load, request, self.timeouts.policy)
                break
            except NodeTimeout:
                if not self._crashed():
                    raise
                self._wait_until_back()
        if not response.success:
            raise RuntimeError(f"policy_server could not load {checkpoint}: {response.message}")

    def ready(self) -> dict[str, bool]:
        """Whether each service, action and stream this robot's trials use is up, by name."""
        ns, s = self.robot, self.sensors
        return {"/policy/get_grasp": self.policy.service_is_ready(), "/policy/load": self.load.service_is_ready(),
                f"{ns}/placement": self.placement.service_is_ready(),
                **({f"{ns}/sim/scene": self.scene.service_is_ready()} if self.scene else {}),
                f"{ns}/perception/learn_background": self.learn.service_is_ready(),
                f"{ns}/planner/plan": self.planner.service_is_ready(), f"{ns} arm action": self.arm.server_is_ready(),
                f"{ns} guarded_move action": self.guarded.server_is_ready(),
                f"{ns} gripper action": self.gripper.server_is_ready(),
                f"{ns}/gripper/change_grasping_mode": self.grasping_mode.service_is_ready(),
                f"{ns}/joint_states": s.joints is not None,
                f"{ns} camera_info": s.info is not None}

    def run_trial(self, trial: PlannedTrial, sampling: Sampling) -> TrialRecord:
        """Run and publish the trial; one during which a node was respawned is run again once the graph is back
        (a trial depends on its plan entry alone, so the re-run is the trial the crash interrupted)."""
        while True:
            msg = self._attempt(trial, sampling)
            crashed = self._crashed()
            if not crashed:
                self.publish(msg)
                return record_from_message(msg)
            self.log.warning(f"trial {trial.trial_id}{' on ' + self.robot if self.robot else ''}: "
                             f"{', '.join(crashed)} restarted during it; running it again when the graph is back")
            self._wait_until_back()
            if self.checkpoint is not None:
                self.use_model(self.checkpoint)

    def _crashed(self) -> list[str]:
        """The nodes respawned since the last recovery."""
        return self.respawns.since(self.seen) if self.respawns else []

    def _wait_until_back(self) -> None:
        """After a respawn: wait for every server, forget the streams of before (a new sim's clock starts again),
        learn the background again."""
        self.seen = self.respawns.count()
        self.sensors.forget()
        # and perception's detections of a frame of the camera as it is now: until perception has seen one, the
        # frames it keeps can be the old sim's, stamped later than the new sim's reset, and would be learned
        streams = lambda: {"a camera frame": bool(self.sensors.rgb),  # noqa: E731
                           "perception of the new frames": self.sensors.perception_current()}
        wait_until_up(lambda: [name for name, up in {**self.ready(), **streams()}.items() if not up],
                      self.startup_timeout, f"the graph is not back {self.startup_timeout:g} s after a respawn")
        self.background_stale = True

    def _attempt(self, trial: PlannedTrial, sampling: Sampling) -> GraspTrial:
        msg = GraspTrial(session=self.session, trial_id=trial.trial_id, phase=trial.phase, stage=trial.stage,
                         design_row=trial.design_row, seed=trial.seed, object_id=trial.object_id,
                         dimension=sampling.stage_dimension if sampling.mode == "cassl_stage" else "",
                         robot=self.robot)
        msg.header.frame_id = BASE_FRAME
        choice = samplers.quasi_random(sampling.values) if sampling.mode == "quasi_random" else records.UNCHOSEN
        msg.controls, msg.sampling_rules = records.controls_msg(choice), [int(r) for r in choice.rules]
        msg.object_crop = records.blank_crop()
        msg.crop_roi.width = msg.crop_roi.height = 1
        start = time.perf_counter()
        try:
            self._trial(trial, sampling, msg)
            msg.success, msg.outcome = True, GraspTrial.OUTCOME_SUCCESS
        except TrialFailed as e:
            msg.outcome, msg.failure_detail = e.outcome, e.detail
        except NodeTimeout as e:
            msg.outcome, msg.failure_detail = GraspTrial.OUTCOME_TIMEOUT, str(e)
        except Exception as e:  # a trial is recorded whatever went wrong
            self.log.error(f"trial {trial.trial_id}: {traceback.format_exc()}")
            msg.outcome, msg.failure_detail = GraspTrial.OUTCOME_ERROR, f"{type(e).__name__}: {e}"
        msg.total_time = time.perf_counter() - start
        msg.header.stamp = time_msg(self.sensors.clock)
        return msg

    # ---- one trial ----------------------------------------------------------------------------------------
    def _trial(self, trial: PlannedTrial, sampling: Sampling, msg: GraspTrial) -> None:
        t = self.timeouts
        reset = self._place(SceneCommand.Request(command=SceneCommand.Request.RESET))
        reset_at = to_seconds(reset.stamp)
        if self.background_stale:
            self._learn_background(reset_at)
        place = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=[trial.object_id],
                                     seed=trial.seed)
        if trial.placement != "random":
            place.poses = [records.yaw_pose(*PLACE_CENTRE, canonical_yaw(trial.placement))]
        placed = self._place(place)  # the new scene's first frame may arrive before this answer
        msg.object_pose = (placed.poses or place.poses or [msg.object_pose])[0]  # a person gives no pose
        placed_at = time.perf_counter()
        seen = self.sensors.detection_after(to_seconds(placed.stamp) - STAMP_EPSILON, t.detection)
        msg.perception_time = time.perf_counter() - placed_at
        self.background_stale = seen is None or len(seen[0].objects) != 1
        if seen is None:
            raise TrialFailed(GraspTrial.OUTCOME_NO_DETECTION, f"no object detected within {t.detection:g} s")
        detections, rgb, depth = seen
        obj = max(detections.objects, key=lambda o: o.mask_area)
        msg.detection = obj
        msg.object_crop, msg.crop_roi = records.object_crop(rgb, obj.bbox)

        t1 = time.perf_counter()
        self._controls(trial, sampling, msg, rgb, obj)
        msg.policy_time = time.perf_counter() - t1
        c = msg.controls
        intr = self._intrinsics()
        poses = grasp_poses_at_pixel(msg.patch_x, msg.patch_y, depth_metres(depth), intr,
                                     self.camera_position, self.camera_rotation, obj.height_pc, obj.table_height,
                                     c.height, c.alpha, c.beta, c.theta)
        msg.grasp_pose = records.pose(poses.grasp, poses.quaternion)

        joints = self.sensors.joints_after(reset_at - STAMP_EPSILON, t.detection)  # the arm after the reset
        if joints is None:
            raise NodeTimeout(f"no {self.robot}/joint_states after the reset within {t.detection:g} s")
        to_pre = self._plan(joints, poses.pre_grasp, poses.quaternion, detections, obj, plan_seed(trial), msg)
        q_pre = to_pre.trajectory.points[-1].positions
        approach = line_waypoints(self.ik, q_pre, poses.approach(LINE_STEPS)[1:], poses.rotation)
        if approach is None:
            raise TrialFailed(GraspTrial.OUTCOME_UNREACHABLE, "no IK solution along the approach line")
        self._grasping_mode(c.mode)  # before the arm moves: the sim checks a kinematic path with the mode's spread
        opening = self.hand.submit(self._gripper, OPEN_POSITION, 0.0, msg, False)  # open while the arm moves
        try:
            self._move(to_pre.trajectory, False, msg, "to the pre-grasp")
        finally:
            opening.result()
        stopped = self._move(line_trajectory(approach, APPROACH_SPEED), True, msg, "on approach", True)
        if "table" in stopped.touched:  # back off so the fingertips can sweep (as cassl_sim.trial does)
            self._back_off(stopped.final_state, poses, msg)
        self._gripper(CLOSED_POSITION, effort_of(c.force), msg)
        closed = time.time_ns()  # what is published from now on shows the hand closed (see sensors.py)
        if not self._fingers_on_something(closed):
            raise TrialFailed(GraspTrial.OUTCOME_MISSED, "no finger touches anything after closing")
        # the squeeze may have pushed the arm: lift from a joint state published after the close
        after_close = self.sensors.joints_published_after(closed, t.detection)
        if after_close is None:
            raise NodeTimeout(f"no {self.robot}/joint_states after closing within {t.detection:g} s")
        self._move(self._lift(after_close), False, msg, "while lifting", True)
        lifted = time.time_ns()
        if self.judge == "scene":
            rise = self._object_rise(msg.object_pose.position.z)
            if rise < LIFT_HEIGHT / 2:
                raise TrialFailed(GraspTrial.OUTCOME_SLIPPED, f"object lost during lift (rose {100 * rise:.1f} cm)")
            return
        verdict = self._sensed_verdict(obj, depth, intr, lifted)
        if not verdict.success:
            raise TrialFailed(GraspTrial.OUTCOME_SLIPPED, f"object lost during lift: {verdict.detail}")

    def _learn_background(self, reset_at: float) -> None:
        """Perception learns the empty table from the reset's first frames (the first stamped at `reset_at`):
        the same frames, noise included, whenever and on whichever robot it is learned."""
        request = LearnBackground.Request(after=time_msg(reset_at - STAMP_EPSILON))
        learned = self.calls.service(self.learn, request, self.timeouts.learn_background)
        if not learned.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"perception: {learned.message}")
        self.background_stale = False

    def _place(self, request: SceneCommand.Request) -> SceneCommand.Response:
        """The placement step (RESET: the table cleared and the arm home; PLACE: the planned object put there),
        answered by the sim or a person; an answer for other objects than asked is an error."""
        response = self.calls.service(self.placement, request, self.timeouts.placement)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"placement: {response.message}")
        if list(response.object_ids) != list(request.object_ids):
            asked, answered = ", ".join(request.object_ids) or "an empty table", ", ".join(response.object_ids)
            raise TrialFailed(GraspTrial.OUTCOME_ERROR,
                              f"placement: asked for {asked}, the answer is for {answered or 'an empty table'}")
        return response

    def _controls(self, trial: PlannedTrial, sampling: Sampling, msg: GraspTrial, rgb: Image,
                  obj: DetectedObject) -> None:
        """Fill controls, rules, patch and model id: the design row at a seeded random patch, or the policy's."""
        if sampling.mode == "quasi_random":
            rng = np.random.default_rng(trial.seed)
            box = obj.bbox
            msg.patch_x = int(box.x_offset + rng.integers(box.width))
            msg.patch_y = int(box.y_offset + rng.integers(box.height))
            return
        request = GetGraspPolicy.Request(image=rgb, object=obj, mode=POLICY_MODES[sampling.mode],
                                         stage_dimension=sampling.stage_dimension,
                                         learned_dimensions=list(sampling.learned), epsilon=sampling.epsilon,
                                         seed=trial.seed)
        response = self.calls.service(self.policy, request, self.timeouts.policy)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"policy: {response.message}")
        msg.controls, msg.sampling_rules = response.controls, list(response.sampling_rules)
        msg.patch_x, msg.patch_y, msg.model_id = response.patch_x, response.patch_y, response.model_id
        msg.probabilities = list(response.probabilities)

    def _intrinsics(self) -> Intrinsics:
        info = self.sensors.info
        if info is None:
            return Intrinsics()
        return Intrinsics(info.width, info.height, info.k[0], info.k[4], info.k[2], info.k[5])

    def _plan(self, start: JointState, position, quaternion, obstacles: DetectedObjects, target: DetectedObject,
              seed: int, msg: GraspTrial) -> PlanArm.Response:
        """To the pre-grasp around the detections; the hand may enter the target's box (the box is the bbox's
        footprint grown, up to twice the object's: the open fingers reach over it as they come to grasp)."""
        goal = PoseStamped()
        goal.header.frame_id = BASE_FRAME
        goal.pose = records.pose(position, quaternion)
        request = PlanArm.Request(start=start, goal_pose=goal, obstacles=obstacles, allowed_contacts=[str(target.id)],
                                  seed=seed)
        t0 = time.perf_counter()
        response = self.calls.service(self.planner, request, self.timeouts.plan)
        if response.result == PlanArm.Request.RESULT_NO_PLAN and self.replan_budget > 0:  # out of time, not of ways
            request.time_budget = self.replan_budget
            response = self.calls.service(self.planner, request, self.timeouts.plan + self.replan_budget)
        msg.planning_time += time.perf_counter() - t0
        if response.result != PlanArm.Request.RESULT_OK:
            raise TrialFailed(PLAN_OUTCOMES.get(response.result, GraspTrial.OUTCOME_ERROR),
                              f"planning the pre-grasp: {response.message}")
        return response

    def _move(self, trajectory: JointTrajectory, guarded: bool, msg: GraspTrial, what: str, blocked_ok: bool = False):
        """Execute on the arm: the guarded approach on guarded_move (it stops on a hand contact and says what
        the hand touches), any other motion on the arm's FollowJointTrajectory. An arm that hits something is
        a collision; a motion that ends off its goal is an error unless it may end blocked (the approach on
        contact, the lift under a load)."""
        t0 = time.perf_counter()
        try:
            if guarded:
                result = self.calls.action(self.guarded, ExecuteTrajectory.Goal(trajectory=trajectory,
                                                                                 stop_on_contact=True),
                                           self.timeouts.arm)
                code, message = GUARDED_ERRORS.get(result.error_code, ARM_ERROR), result.message
            else:
                result = self.calls.action(self.arm, FollowJointTrajectory.Goal(trajectory=trajectory),
                                           self.timeouts.arm)
                code, message = ARM_ERRORS.get(result.error_code, ARM_ERROR), result.error_string
        except Rejected as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, str(e)) from None
        finally:
            msg.execution_time += time.perf_counter() - t0
        if code == ARM_COLLISION:
            raise TrialFailed(GraspTrial.OUTCOME_COLLISION, f"{message} {what}")
        if code == ARM_ERROR or (code == ARM_OFF_GOAL and not blocked_ok):
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"arm {what}: {message}")
        return result

    def _back_off(self, state: JointState, poses, msg: GraspTrial) -> None:
        """TABLE_BACKOFF back along the approach axis from where the guarded approach stopped on the table
        (the open fingertips first swing down as they close); none where no straight line exists."""
        waypoints = self._tcp_line(arm_positions(state), -poses.axis * TABLE_BACKOFF, 2)
        if waypoints is not None:
            self._move(line_trajectory(waypoints, APPROACH_SPEED), False, msg, "backing off the table", True)

    def _tcp_line(self, q_now: np.ndarray, offset: np.ndarray, steps: int) -> np.ndarray | None:
        """Joint waypoints moving the TCP straight by `offset` [m] from where `q_now` puts it, orientation
        kept (IK at `steps` points along the line); None where IK breaks the line."""
        position, rotation = self.ik.chain.pose(q_now)
        line = np.linspace(position, position + offset, steps + 1)[1:]
        return line_waypoints(self.ik, q_now, line, rotation)

    def _lift(self, state: JointState) -> JointTrajectory:
        """Straight up LIFT_HEIGHT from the arm's state (IK along the line), else up by the shoulder; then
        HOLD_TIME still at the top (as cassl_sim.trial), so the judge can look as soon as it ends."""
        q_now = arm_positions(state)
        waypoints = self._tcp_line(q_now, np.array([0.0, 0.0, LIFT_HEIGHT]), LINE_STEPS)
        if waypoints is None:
            q_up = np.array(q_now)
            q_up[1] -= SHOULDER_LIFT
            waypoints = np.array([q_now, q_up])
        lift = line_trajectory(waypoints, LIFT_SPEED)
        top = lift.points[-1]
        hold = JointTrajectoryPoint(positions=top.positions,
                                    time_from_start=duration_msg(to_seconds(top.time_from_start) + HOLD_TIME))
        lift.points.append(hold)
        return lift

    def _object_rise(self, placed_z: float) -> float:
        """The `scene` judge: how far the object rose [m], from the sim's scene (a PLACE of no object answers
        with the poses of what is there)."""
        scene = self.calls.service(self.scene, SceneCommand.Request(command=SceneCommand.Request.PLACE),
                                   self.timeouts.placement)
        if not scene.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"sim scene: {scene.message}")
        return max((p.position.z for p in scene.poses), default=placed_z) - placed_z

    def _sensed_verdict(self, obj: DetectedObject, depth_before: Image, intr: Intrinsics, lifted: int):
        """The `sensed` judge (cassl.robot.judge) after the hold: the fingers the hand's status calls stopped
        on something, and how much of the object's place on the table reads another depth in a frame; both
        published after the lift's result came (wall time `lifted`, ns)."""
        t = self.timeouts
        status = self.sensors.hand_status_published_after(lifted, t.gripper)
        after = self.sensors.depth_published_after(lifted, t.detection)
        if status is None or after is None:
            raise NodeTimeout(f"no {self.robot}/gripper/status or depth frame after the lift within "
                              f"{max(t.gripper, t.detection):g} s")
        closing = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
        fingers = sum(getattr(status, f"finger_{f}_object_detection").status == closing for f in rd.FINGERS)
        before = depth_metres(depth_before)
        camera = Camera(intr.fx, intr.fy, intr.cx, intr.cy, self.camera_position, self.camera_rotation)
        box = obj.bbox
        mask = object_mask(before, (box.x_offset, box.y_offset, box.width, box.height), camera, obj.table_height,
                           self.judge_config)
        return judge(fingers, moved_share(mask, before, depth_metres(after), self.judge_config),
                     self.judge_config)

    def _grasping_mode(self, mode: int) -> None:
        """The hand's mode: the spread of fingers B and C (a Robotiq hand re-opens on a mode change). Set
        before the arm moves, not beside it: in the sim the order of the two decided which spread a
        kinematic move to the pre-grasp was checked with."""
        request = ChangeGraspingMode.Request(mode=GraspingMode(mode=ROBOTIQ_MODES[mode]))
        if not self.calls.service(self.grasping_mode, request, self.timeouts.gripper).success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"gripper: mode {mode} refused")

    def _gripper(self, position: float, effort: float, msg: GraspTrial, timed: bool = True):
        """control_msgs/GripperCommand (normalised: 0 open .. 1 closed, effort 0..1 of the grip force range);
        `timed`: its wall time counts as execution (not while the arm moves)."""
        t0 = time.perf_counter()
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = float(position), float(effort)
        try:
            return self.calls.action(self.gripper, goal, self.timeouts.gripper)
        except Rejected as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"gripper: {e}") from None
        finally:
            if timed:
                msg.execution_time += time.perf_counter() - t0

    def _fingers_on_something(self, closed: int) -> bool:
        """Whether the hand's status published after the close's result came (wall time `closed`, ns) says a
        finger stopped on something."""
        status = self.sensors.hand_status_published_after(closed, self.timeouts.gripper)
        if status is None:
            raise NodeTimeout(f"no {self.robot}/gripper/status after closing within {self.timeouts.gripper:g} s")
        closing = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
        return any(getattr(status, f"finger_{f}_object_detection").status == closing for f in rd.FINGERS)
