"""The nodes' answers mapped to a trial's outcome: GraphExecutor and its RobotClient on a fake call layer
(scripted answers of the placement, perception, policy, planner, arm and gripper; no other node runs). Each
test breaks one answer and checks the recorded outcome: the planner's result codes, the arm's collision and
tracking errors, a miss, a slip at the threshold, no detection, a placement of the wrong object, a node that
never answers, an exception, no re-plan, the lift's shoulder fallback, a respawn during a trial and both
judges. The trial's sequence itself is tested without ROS in test_trial.py."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

pytest.importorskip("rclpy")

from geometry_msgs.msg import Pose  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from cassl.experiment.plan import PlannedTrial  # noqa: E402
from cassl.experiment.profile import load_profile  # noqa: E402
from cassl.experiment.steps import Sampling  # noqa: E402
from cassl.orchestrator import answers as answers_module  # noqa: E402
from cassl.orchestrator import trial as trial_module
from cassl.orchestrator.executor import GraphExecutor  # noqa: E402
from cassl.orchestrator.failures import NodeTimeout, Rejected  # noqa: E402
from cassl.orchestrator.respawns import RespawnLog  # noqa: E402
from cassl.orchestrator.robot_client import Timeouts  # noqa: E402
from cassl_base import description as rd  # noqa: E402
from cassl_base.image_conversion import to_image_msg  # noqa: E402
from cassl_base.motion import LIFT_HEIGHT  # noqa: E402
from cassl_base.ros_time import time_msg  # noqa: E402
from cassl_base.transforms import quaternion_matrix  # noqa: E402
from cassl_msgs.action import ExecuteTrajectory  # noqa: E402
from cassl_msgs.msg import DetectedObject, DetectedObjects, GraspTrial  # noqa: E402
from cassl_msgs.srv import GetGraspPolicy, LearnBackground, LoadPolicy, PlanArm, SceneCommand  # noqa: E402
from cassl_planner import cartesian  # noqa: E402
from cassl_planner.grasp import grasp_poses  # noqa: E402
from control_msgs.action import FollowJointTrajectory, GripperCommand  # noqa: E402
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status  # noqa: E402
from robotiq_3f_interfaces.srv import ChangeGraspingMode  # noqa: E402

TRIAL = PlannedTrial(7, 0, 0, 3, "rand_010", 12345)
VALUES = np.array([0.0, 0.0, 0.0, 0.5, 1.0, 40.0])  # theta alpha beta height mode force
PROBABILITIES = [0.25 + 0.5 * (i % 2) for i in range(68)]  # one p per bin of the six controls
OBJECT_Z = 0.75


class FakeGraph:
    """The answers of every node a trial talks to; `answer[name]` can be replaced to break one."""

    def __init__(self, executor: GraphExecutor) -> None:
        self.executor = executor
        self.calls: list[str] = []
        self.rise = LIFT_HEIGHT
        self.q = np.array(rd.HOME)
        self.clock = 10.0
        self.stop = threading.Event()
        self.fingers_stop_on_something, self.closed = True, False
        self.lifted, self.object_stays = False, False  # the sensed judge's depth after the lift: changed or not
        self.joints = threading.Thread(target=self._joint_states, daemon=True)  # as the arm driver at 20 Hz
        self.joints.start()
        self.answer = {"placement": self.scene, "scene": self.scene,
                       "learn_background": lambda r: LearnBackground.Response(success=True),
                       "get_grasp": self.policy, "load": lambda r: LoadPolicy.Response(success=True),
                       "plan": self.plan, "arm": self.arm, "guarded_move": self.guarded_move,
                       "gripper": self.gripper,
                       "change_grasping_mode": lambda r: ChangeGraspingMode.Response(success=True)}

    def _joint_states(self) -> None:
        """Joint states and the hand's status at 20 Hz and camera frames at 5 Hz, as the drivers publish them
        (with perception's detections of each frame)."""
        rgb = np.zeros((480, 640, 3), np.uint8)
        while not self.stop.wait(0.05):
            self.clock += 0.05
            self.executor.client.sensors.on_joints(JointState(header=_header(self.clock), name=list(rd.ARM_JOINTS),
                                                       position=[float(v) for v in self.q]), _published_now())
            self.executor.client.sensors.on_hand_status(self._hand_status(), _published_now())
            if round(self.clock * 20) % 4 == 0:  # a frame at 5 Hz, and perception's (empty) detections of it
                self.executor.client.sensors.on_rgb(to_image_msg(rgb, "rgb8", "camera", time_msg(self.clock)))
                depth = to_image_msg(self._depth(), "32FC1", "camera", time_msg(self.clock))
                self.executor.client.sensors.on_depth(depth, _published_now())
                self.executor.client.sensors.on_detections(DetectedObjects(header=_header(self.clock)))

    def _depth(self) -> np.ndarray:
        """1 m everywhere; after the lift, 1.2 m in the object's box unless the object stayed."""
        depth = np.ones((480, 640), np.float32)
        if self.lifted and not self.object_stays:
            depth[220:250, 300:340] = 1.2
        return depth

    # the call layer's interface
    def service(self, client, request, timeout=None):
        name = client.srv_name.rsplit("/", 1)[-1]
        self.calls.append(name)
        return self.answer[name](request)

    def action(self, client, goal, timeout=None):
        name = client._action_name.split("/")[-1]
        name = {"follow_joint_trajectory": "arm", "gripper_cmd": "gripper"}.get(name, name)
        self.calls.append(name)
        return self.answer[name](goal)

    # the nodes' answers when all goes well
    def scene(self, request):
        sensors = self.executor.client.sensors
        if request.command == SceneCommand.Request.RESET:
            self.q, self.lifted, self.closed = np.array(rd.HOME), False, False
            return SceneCommand.Response(success=True, stamp=time_msg(self.clock))
        if request.object_ids:  # the placement: its first frame and detections
            now = self.clock
            rgb = to_image_msg(np.zeros((480, 640, 3), np.uint8), "rgb8", "camera", time_msg(now))
            depth = to_image_msg(np.ones((480, 640), np.float32), "32FC1", "camera", time_msg(now))
            sensors.on_rgb(rgb)
            sensors.on_depth(depth, _published_now())
            obj = DetectedObject(id=0, mask_area=900, height_pc=OBJECT_Z, table_height=0.70)
            obj.bbox.x_offset, obj.bbox.y_offset, obj.bbox.width, obj.bbox.height = 300, 220, 40, 30
            sensors.on_detections(DetectedObjects(header=_header(now), objects=[obj]))
            return SceneCommand.Response(success=True, stamp=time_msg(now), object_ids=list(request.object_ids),
                                         poses=[_pose(OBJECT_Z)])
        return SceneCommand.Response(success=True, stamp=time_msg(self.clock), poses=[_pose(OBJECT_Z + self.rise)])

    def policy(self, request):
        r = GetGraspPolicy.Response(success=True, patch_x=320, patch_y=235, sampling_rules=[2] * 6, model_id="m",
                                    probabilities=PROBABILITIES)
        c = r.controls
        c.theta, c.alpha, c.beta, c.height, c.mode, c.force = (float(v) for v in VALUES)
        c.mode = int(VALUES[4])
        return r

    def plan(self, request):
        p = request.goal_pose.pose.position
        o = request.goal_pose.pose.orientation
        solved = self.executor.client.ik.solve(np.array([p.x, p.y, p.z]), quaternion_matrix((o.x, o.y, o.z, o.w)),
                                        np.random.default_rng(0))
        q = solved.q
        assert q is not None, "the scripted grasp must be reachable"
        points = [JointTrajectoryPoint(positions=list(request.start.position)),
                  JointTrajectoryPoint(positions=[float(v) for v in q])]
        points[1].time_from_start.sec = 1
        return PlanArm.Response(result=PlanArm.Request.RESULT_OK,
                                trajectory=JointTrajectory(joint_names=list(rd.ARM_JOINTS), points=points))

    def arm(self, goal):  # control_msgs/FollowJointTrajectory
        self.q = np.array(goal.trajectory.points[-1].positions)
        self.lifted = self.closed  # an arm motion after the close is the lift
        return FollowJointTrajectory.Result(error_code=FollowJointTrajectory.Result.SUCCESSFUL)

    def guarded_move(self, goal):
        self.q = np.array(goal.trajectory.points[-1].positions)
        final = JointState(name=list(rd.ARM_JOINTS), position=list(goal.trajectory.points[-1].positions))
        return ExecuteTrajectory.Result(error_code=ExecuteTrajectory.Goal.ERROR_NONE, final_state=final)

    def gripper(self, goal):  # control_msgs/GripperCommand, normalised
        self.closed = goal.command.position == 1.0
        return GripperCommand.Result(reached_goal=not self.closed or not self.fingers_stop_on_something)

    def _hand_status(self) -> Status:
        """The hand's status as its driver sends it: closed on something, or at the requested position."""
        on_object = self.closed and self.fingers_stop_on_something
        status_of = ObjectDetectionStatus
        code = status_of.OBJECT_DETECTED_CLOSING if on_object else status_of.AT_REQUESTED_POSITION
        status = Status()
        for f in "abc":
            getattr(status, f"finger_{f}_object_detection").status = code
        return status


def _header(t: float):
    from std_msgs.msg import Header
    return Header(stamp=time_msg(t), frame_id="base_link")


def _published_now() -> dict:
    """The MessageInfo of a message published now (what rclpy hands a two-argument callback)."""
    return {"source_timestamp": time.time_ns()}


def _pose(z: float) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = 0.63, 0.0, z
    pose.orientation.w = 1.0
    return pose


def _graph(ros_node, monkeypatch, judge: str):
    monkeypatch.setattr(trial_module, "grasp_poses_at_pixel",
                        lambda *a: grasp_poses(0.63, 0.0, OBJECT_Z, 0.70, 0.5, 0.0, 0.0, 0.0))
    published = []
    executor = GraphExecutor(ros_node, load_profile("smoke"), "outcomes", Timeouts(detection=0.5),
                             lambda msg, result: published.append(msg), judge=judge)
    fake = FakeGraph(executor)
    monkeypatch.setattr(executor.client.calls, "service", fake.service)  # the Caller every part of the client uses
    monkeypatch.setattr(executor.client.calls, "action", fake.action)
    fake.published = published
    yield executor, fake
    fake.stop.set()
    fake.joints.join()


@pytest.fixture
def graph(ros_node, monkeypatch):
    yield from _graph(ros_node, monkeypatch, "scene")


def run(graph, sampling=Sampling("greedy")) -> GraspTrial:
    executor, fake = graph
    executor.run_trial(TRIAL, sampling)
    (msg,) = fake.published
    return msg


def test_a_trial_that_goes_well_is_a_success(graph):
    msg = run(graph)
    assert (msg.success, msg.outcome) == (True, GraspTrial.OUTCOME_SUCCESS), msg.failure_detail
    assert np.allclose(msg.probabilities, PROBABILITIES) and msg.model_id == "m"  # the answer's p_ij, for audits
    assert graph[1].calls[:4] == ["placement", "learn_background", "placement", "get_grasp"]
    assert graph[1].calls[-1] == "scene"  # the scene judge asks the sim where the object is


@pytest.mark.parametrize("result, outcome", [
    (PlanArm.Request.RESULT_UNREACHABLE, GraspTrial.OUTCOME_UNREACHABLE),
    (PlanArm.Request.RESULT_GOAL_IN_COLLISION, GraspTrial.OUTCOME_COLLISION),
    (PlanArm.Request.RESULT_NO_PLAN, GraspTrial.OUTCOME_PLAN_FAILED),
    (PlanArm.Request.RESULT_INVALID_REQUEST, GraspTrial.OUTCOME_ERROR),
])
def test_the_planner_result_codes_map_to_outcomes(graph, result, outcome):
    graph[1].answer["plan"] = lambda r: PlanArm.Response(result=result, message="scripted")
    msg = run(graph)
    assert (msg.success, msg.outcome) == (False, outcome)
    assert graph[1].calls.count("plan") == 1  # a seeded search bounded by a count: asking again changes nothing


FJT, GUARDED = FollowJointTrajectory.Result, ExecuteTrajectory.Goal


@pytest.mark.parametrize("action, which, code, outcome", [
    ("arm", 0, FJT.PATH_TOLERANCE_VIOLATED, GraspTrial.OUTCOME_COLLISION),  # to the pre-grasp
    ("guarded_move", 0, GUARDED.ERROR_COLLISION, GraspTrial.OUTCOME_COLLISION),  # on approach
    ("arm", 0, FJT.GOAL_TOLERANCE_VIOLATED, GraspTrial.OUTCOME_ERROR),  # a transit may not end blocked
    ("guarded_move", 0, GUARDED.ERROR_TRACKING, GraspTrial.OUTCOME_SUCCESS),  # the approach may (on contact)
    ("arm", 1, FJT.GOAL_TOLERANCE_VIOLATED, GraspTrial.OUTCOME_SUCCESS),  # and the lift (under a load)
    ("guarded_move", 0, GUARDED.ERROR_INVALID_TRAJECTORY, GraspTrial.OUTCOME_ERROR),
    ("arm", 0, FJT.INVALID_JOINTS, GraspTrial.OUTCOME_ERROR),
    ("arm", 1, FJT.INVALID_GOAL, GraspTrial.OUTCOME_ERROR),
    ("arm", 1, FJT.OLD_HEADER_TIMESTAMP, GraspTrial.OUTCOME_ERROR),
])
def test_arm_errors_map_to_outcomes(graph, action, which, code, outcome):
    """The `which`-th goal of one arm action (FollowJointTrajectory: to the pre-grasp, the lift; guarded_move:
    the approach) ends with `code`."""
    fake = graph[1]
    good, moves = fake.answer[action], []

    def scripted(goal):
        moves.append(goal)
        result = good(goal)
        if len(moves) == which + 1:
            result.error_code = code
            if action == "arm":
                result.error_string = "scripted"
            else:
                result.message = "scripted"
        return result

    fake.answer[action] = scripted
    msg = run(graph)
    assert msg.outcome == outcome, msg.failure_detail
    assert len(moves) > which


def test_closing_on_nothing_is_a_miss(graph):
    graph[1].fingers_stop_on_something = False
    assert run(graph).outcome == GraspTrial.OUTCOME_MISSED


def test_the_hand_is_driven_as_a_robotiq_driver_is(graph):
    """The controls' mode through change_grasping_mode (Robotiq's numbers), then GripperCommand normalised:
    open 0, close 1 with the controls' force as max_effort."""
    fake, requests, goals = graph[1], [], []
    good_mode, good_gripper = fake.answer["change_grasping_mode"], fake.answer["gripper"]
    fake.answer["change_grasping_mode"] = lambda r: requests.append(r) or good_mode(r)
    fake.answer["gripper"] = lambda g: goals.append(g) or good_gripper(g)
    assert run(graph).outcome == GraspTrial.OUTCOME_SUCCESS
    assert [r.mode.mode for r in requests] == [0]  # the controls' mode 1 (basic) is Robotiq's BASIC = 0
    assert [(g.command.position, g.command.max_effort) for g in goals] == [(0.0, 0.0), (1.0, pytest.approx(25 / 45))]


def test_a_refused_mode_or_a_rejected_gripper_goal_is_an_error(graph):
    fake = graph[1]
    fake.answer["change_grasping_mode"] = lambda r: ChangeGraspingMode.Response(success=False)
    assert "mode 1 refused" in run(graph).failure_detail
    fake.published.clear()
    fake.answer["change_grasping_mode"] = lambda r: ChangeGraspingMode.Response(success=True)

    def rejected(goal):
        raise Rejected("gripper_cmd: goal rejected (1 tries)")

    fake.answer["gripper"] = rejected
    msg = run(graph)
    assert msg.outcome == GraspTrial.OUTCOME_ERROR and "rejected" in msg.failure_detail


@pytest.mark.parametrize("rise, outcome", [(LIFT_HEIGHT / 2 - 0.001, GraspTrial.OUTCOME_SLIPPED),
                                           (LIFT_HEIGHT / 2 + 0.001, GraspTrial.OUTCOME_SUCCESS)])
def test_the_slip_threshold_is_half_the_lift(graph, rise, outcome):
    graph[1].rise = rise
    assert run(graph).outcome == outcome


def test_no_detection_after_the_placement(graph):
    fake = graph[1]
    good = fake.scene

    def scene(request):
        response = good(request)
        if request.object_ids:
            graph[0].client.sensors.detections.clear()  # perception saw nothing
        return response

    fake.answer["placement"] = scene
    msg = run(graph)
    assert msg.outcome == GraspTrial.OUTCOME_NO_DETECTION and "no object detected" in msg.failure_detail


def test_a_node_that_never_answers_is_a_timeout_and_an_exception_an_error(graph):
    fake = graph[1]

    def silent(request):
        raise NodeTimeout("/planner/plan: no answer within 10 s (3 tries)")

    fake.answer["plan"] = silent
    msg = run(graph)
    assert msg.outcome == GraspTrial.OUTCOME_TIMEOUT and "no answer" in msg.failure_detail
    fake.published.clear()
    fake.answer["get_grasp"] = lambda r: 1 / 0
    msg = run(graph)
    assert msg.outcome == GraspTrial.OUTCOME_ERROR and msg.failure_detail.startswith("ZeroDivisionError")


def test_the_lift_falls_back_to_the_shoulder_when_no_straight_line_exists(graph, monkeypatch):
    executor, fake = graph
    lifts = []
    good = fake.arm

    def arm(goal):
        lifts.append(goal.trajectory)
        return good(goal)

    fake.answer["arm"] = arm
    monkeypatch.setattr(cartesian, "tcp_line", lambda *a: None)
    assert run(graph).outcome == GraspTrial.OUTCOME_SUCCESS
    lift = lifts[-1]
    start, top = np.array(lift.points[0].positions), np.array(lift.points[-1].positions)
    assert top[1] - start[1] == pytest.approx(-cartesian.SHOULDER_LIFT)
    assert np.allclose(np.delete(top, 1), np.delete(start, 1))


def test_a_trial_during_which_a_node_was_respawned_is_run_again_and_recorded_once(graph, tmp_path, monkeypatch):
    executor, fake = graph
    log = tmp_path / "respawns.log"
    executor.respawns, executor.seen = RespawnLog(log), 0
    executor.checkpoint = tmp_path / "m.pt"
    monkeypatch.setattr(executor, "ready", lambda: {"every server": True})
    good, plans = fake.plan, []

    def plan(request):  # the planner is killed (and respawned) during the first try
        plans.append(request)
        if len(plans) == 1:
            log.write_text("1.0 planner 9\n")
            raise NodeTimeout("/planner/plan: no answer")
        return good(request)

    fake.answer["plan"] = plan
    msg = run(graph)  # one record only
    assert msg.outcome == GraspTrial.OUTCOME_SUCCESS and len(plans) == 2
    assert fake.calls.count("load") == 1  # the model loaded again after the respawn
    assert fake.calls.count("learn_background") == 2  # and the background learned again


def test_a_placement_of_another_object_or_a_refused_one_is_an_error(graph):
    """A person (`cassl placement`) may put another object than the plan's, or none: the trial says so."""
    fake = graph[1]
    good = fake.scene

    def other(request):
        response = good(request)
        response.object_ids = ["rand_020"] if request.object_ids else []
        return response

    fake.answer["placement"] = other
    msg = run(graph)
    assert msg.outcome == GraspTrial.OUTCOME_ERROR
    assert msg.failure_detail == "placement: asked for rand_010, the answer is for rand_020"
    fake.published.clear()
    fake.answer["placement"] = lambda r: SceneCommand.Response(success=False, message="the operator skipped it")
    assert run(graph).failure_detail == "placement: the operator skipped it"


@pytest.fixture
def sensed(ros_node, monkeypatch):
    """The sensed judge, the object's mask taken as its box (cassl_base.judge.object_mask is tested apart)."""

    def box_mask(depth, bbox, *args):
        x, y, w, h = bbox
        mask = np.zeros(depth.shape, bool)
        mask[y:y + h, x:x + w] = True
        return mask

    monkeypatch.setattr(answers_module, "object_mask", box_mask)  # where the sensed judge looks it up
    yield from _graph(ros_node, monkeypatch, "sensed")


def test_the_sensed_judge_needs_a_finger_on_the_object_and_its_place_changed(sensed):
    executor, fake = sensed
    msg = run(sensed)
    assert msg.outcome == GraspTrial.OUTCOME_SUCCESS, msg.failure_detail
    assert "scene" not in fake.calls  # nothing asks the sim
    fake.published.clear()
    fake.object_stays = True
    msg = run(sensed)
    assert msg.outcome == GraspTrial.OUTCOME_SLIPPED
    assert msg.failure_detail == "object lost during lift: 3 finger(s) on something, 0% of the object's pixels changed"
    fake.published.clear()
    fake.object_stays, good = False, fake.arm

    def dropped(goal):  # the lift: the fingers close on nothing as the object falls
        result = good(goal)
        fake.fingers_stop_on_something = not fake.lifted
        return result

    fake.answer["arm"] = dropped
    msg = run(sensed)
    assert msg.outcome == GraspTrial.OUTCOME_SLIPPED
    assert msg.failure_detail == "object lost during lift: no finger stopped on anything after the lift"
