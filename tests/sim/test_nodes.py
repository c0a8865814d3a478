"""sim_world node over DDS, in its own process: camera topics, actions, scene service, bad commands."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from builtin_interfaces.msg import Duration  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image, JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from cassl_base import description as rd  # noqa: E402
from cassl_msgs.action import ExecuteTrajectory  # noqa: E402
from cassl_msgs.srv import SceneCommand  # noqa: E402
from control_msgs.action import FollowJointTrajectory, GripperCommand  # noqa: E402
from control_msgs.msg import JointTolerance  # noqa: E402
from robotiq_3f_interfaces.msg import GraspingMode, ObjectDetectionStatus, Status  # noqa: E402
from robotiq_3f_interfaces.srv import ChangeGraspingMode  # noqa: E402

CONFIG = Path(__file__).resolve().parents[2] / "config" / "sim.yaml"


def start_sim(start_node, **params) -> subprocess.Popen:
    return start_node("sim_world", CONFIG, parameters=params)


def start_sim_with_clients(start_node, ros_node):
    """The sim (3x real time) and ready clients of its arm (control_msgs/FollowJointTrajectory) and gripper
    (control_msgs/GripperCommand, as the Robotiq driver's gripper_cmd) actions and scene service."""
    proc = start_sim(start_node, camera_rate=2.0, real_time_factor=3.0)
    arm = ActionClient(ros_node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    hand = ActionClient(ros_node, GripperCommand, "/gripper/gripper_cmd")
    scene = ros_node.create_client(SceneCommand, "/sim/scene")
    assert arm.wait_for_server(timeout_sec=30) and hand.wait_for_server(timeout_sec=10)
    assert scene.wait_for_service(timeout_sec=10)
    return proc, arm, hand, scene


def _t(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def test_camera_topics_rate_encoding_frames(start_node, ros_node, spin_until):
    proc = start_sim(start_node, camera_rate=10.0, real_time_factor=1.0)
    rgb, depth, info, joints = [], [], [], []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", rgb.append, 10)
    ros_node.create_subscription(Image, "/head_camera/depth_registered/image_raw", depth.append, 10)
    ros_node.create_subscription(CameraInfo, "/head_camera/rgb/camera_info", info.append, 10)
    ros_node.create_subscription(JointState, "/joint_states", joints.append, 10)
    assert spin_until(ros_node, lambda: len(rgb) >= 12 and len(depth) >= 12 and len(info) >= 12, 40.0), \
        (len(rgb), len(depth), len(info), proc.poll())
    periods = [_t(b.header.stamp) - _t(a.header.stamp) for a, b in zip(rgb[1:], rgb[2:])]
    assert all(abs(p - 0.1) < 0.01 for p in periods), periods  # 10 Hz of sim time
    assert {m.encoding for m in rgb} == {"rgb8"} and {m.encoding for m in depth} == {"32FC1"}
    for m in rgb[:1] + depth[:1] + info[:1]:
        assert m.header.frame_id == rd.CAMERA_FRAME
        assert (m.width, m.height) == (640, 480)
    assert depth[0].step == 640 * 4 and rgb[0].step == 640 * 3
    assert info[0].k[0] == pytest.approx(570.3422) and info[0].k[2] == pytest.approx(319.5)
    assert joints and list(joints[-1].name[:7]) == list(rd.ARM_JOINTS)


def _call_action(node, spin_until, client, goal, timeout=30.0):
    future = client.send_goal_async(goal)
    assert spin_until(node, future.done, timeout)
    handle = future.result()
    assert handle.accepted
    result = handle.get_result_async()
    assert spin_until(node, result.done, timeout)
    return result.result().result


def _trajectory(points):
    traj = JointTrajectory(joint_names=list(rd.ARM_JOINTS))
    for t, q in points:
        traj.points.append(JointTrajectoryPoint(positions=[float(v) for v in q],
                                                time_from_start=Duration(sec=int(t), nanosec=int((t % 1) * 1e9))))
    return traj


FJT = FollowJointTrajectory.Result


def _arm_now(node, spin_until) -> list[float]:
    """The arm's joint positions in /joint_states published from now on."""
    states: list[JointState] = []
    sub = node.create_subscription(JointState, "/joint_states", states.append, 10)
    try:
        assert spin_until(node, lambda: len(states) >= 2, 10)
    finally:
        node.destroy_subscription(sub)
    return [states[-1].position[list(states[-1].name).index(j)] for j in rd.ARM_JOINTS]


def _grip(position: float, effort: float) -> GripperCommand.Goal:
    goal = GripperCommand.Goal()
    goal.command.position, goal.command.max_effort = position, effort
    return goal


def _hand_status(node, spin_until, settled=lambda status: True) -> Status:
    """The hand's status as published from now on (from the third, so none sent before the call counts), once
    `settled` holds for it (fingers still moving after a goal ended: the sim runs on between goals here)."""
    statuses: list[Status] = []
    sub = node.create_subscription(Status, "/gripper/status", statuses.append, 10)
    try:
        assert spin_until(node, lambda: len(statuses) >= 3 and settled(statuses[-1]), 10), statuses[-1:]
    finally:
        node.destroy_subscription(sub)
    return statuses[-1]


def _finger_codes(status: Status) -> list[int]:
    return [getattr(status, f"finger_{f}_object_detection").status for f in "abc"]


def _xyz(pose) -> list[float]:
    return [pose.position.x, pose.position.y, pose.position.z]


def test_actions_scene_and_bad_commands(start_node, ros_node, spin_until):
    proc, arm, hand, scene = start_sim_with_clients(start_node, ros_node)

    def scene_call(**kw):  # a scene command is idempotent: sent again if its answer is lost
        return spin_until.call(ros_node, scene, SceneCommand.Request(**kw), 20)

    placed = scene_call(command=SceneCommand.Request.PLACE, object_ids=["box_05x05x05"], seed=3)
    assert placed.success and placed.object_ids == ["box_05x05x05"]
    assert placed.poses[0].position.z == pytest.approx(0.725, abs=0.01)
    again = scene_call(command=SceneCommand.Request.PLACE, object_ids=["box_05x05x05"], seed=3)  # a retried call
    assert again.object_ids == ["box_05x05x05"]  # the same scene, no second box
    # the same place, to micrometres (a settled body still creeps a few micrometres)
    assert _xyz(again.poses[0]) == pytest.approx(_xyz(placed.poses[0]), abs=1e-4)
    unchanged = scene_call(command=SceneCommand.Request.PLACE)  # placing nothing changes nothing
    assert unchanged.object_ids == ["box_05x05x05"]
    assert _xyz(unchanged.poses[0]) == pytest.approx(_xyz(again.poses[0]), abs=1e-4)
    bad_scene = scene_call(command=SceneCommand.Request.PLACE, object_ids=["no_such_object"])
    assert not bad_scene.success and "no_such_object" in bad_scene.message
    placement = ros_node.create_client(SceneCommand, "/placement")  # the trial's placement step, answered alike
    assert placement.wait_for_service(timeout_sec=10)
    asked = spin_until.call(ros_node, placement, SceneCommand.Request(command=SceneCommand.Request.PLACE,
                                                                      object_ids=["box_05x05x05"], seed=3), 20)
    assert asked.object_ids == ["box_05x05x05"]
    assert _xyz(asked.poses[0]) == pytest.approx(_xyz(placed.poses[0]), abs=1e-4)

    home = list(rd.HOME)
    moved = list(home)
    moved[0] += 0.3
    feedback = []
    future = arm.send_goal_async(FollowJointTrajectory.Goal(trajectory=_trajectory([(0.5, home), (1.5, moved)])),
                                 feedback_callback=lambda m: feedback.append(m.feedback))
    assert spin_until(ros_node, future.done, 30) and future.result().accepted
    done = future.result().get_result_async()
    assert spin_until(ros_node, done.done, 30)
    ok = done.result().result
    assert ok.error_code == FJT.SUCCESSFUL, ok.error_string
    assert _arm_now(ros_node, spin_until)[0] == pytest.approx(moved[0], abs=0.05)
    assert feedback and list(feedback[-1].joint_names) == list(rd.ARM_JOINTS)
    assert len(feedback[-1].desired.positions) == 7 and len(feedback[-1].error.positions) == 7

    beyond = list(home)
    beyond[1] = rd.ARM_UPPER[1] + 0.2
    nan = list(home)
    nan[3] = math.nan
    unknown = _trajectory([(1.0, home)])
    unknown.joint_names[2] = "elbow_joint"
    multi_dof = FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, moved)]))
    multi_dof.multi_dof_trajectory.joint_names = ["base"]
    bad_tolerance = FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, moved)]),
                                               goal_tolerance=[JointTolerance(name="elbow_joint", position=0.1)])
    bad_goals = [
        ("beyond its limits", FJT.INVALID_GOAL, FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, beyond)]))),
        ("non-finite", FJT.INVALID_GOAL, FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, nan)]))),
        ("does not increase", FJT.INVALID_GOAL,
         FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, home), (1.0, moved)]))),
        ("timestamps too close", FJT.INVALID_GOAL,  # the arm is at `moved`: 0.3 rad in 10 ms
         FollowJointTrajectory.Goal(trajectory=_trajectory([(0.01, home)]))),
        ("joint_names must be the 7 arm joints", FJT.INVALID_JOINTS, FollowJointTrajectory.Goal(trajectory=unknown)),
        ("multi_dof_trajectory must be empty", FJT.INVALID_GOAL, multi_dof),
        ("unknown joints ['elbow_joint']", FJT.INVALID_JOINTS, bad_tolerance),
    ]
    for expected, code, goal in bad_goals:
        res = _call_action(ros_node, spin_until, arm, goal)
        assert (res.error_code, expected in res.error_string) == (code, True), (expected, res.error_string)
    guarded = ActionClient(ros_node, ExecuteTrajectory, "/guarded_move")
    assert guarded.wait_for_server(timeout_sec=10)
    res = _call_action(ros_node, spin_until, guarded, ExecuteTrajectory.Goal(trajectory=_trajectory([(1.0, nan)]),
                                                                             stop_on_contact=True))
    assert res.error_code == ExecuteTrajectory.Goal.ERROR_INVALID_TRAJECTORY and "non-finite" in res.message

    mode = ros_node.create_client(ChangeGraspingMode, "/gripper/change_grasping_mode")
    for refused in (GraspingMode.SCISSOR, 9):  # no scissor mode in this hand; 9 is no mode
        answer = spin_until.call(ros_node, mode, ChangeGraspingMode.Request(mode=GraspingMode(mode=refused)), 20)
        assert not answer.success
    for goal in (_grip(0.5, 0.5), _grip(1.0, 2.0), _grip(1.0, math.nan), _grip(math.inf, 0.5)):
        future = hand.send_goal_async(goal)  # refused, as the Robotiq driver refuses max_effort > 1
        assert spin_until(ros_node, future.done, 30) and not future.result().accepted

    closed = _call_action(ros_node, spin_until, hand, _grip(1.0, 0.3))
    assert closed.position > 0.5 and closed.effort == pytest.approx(0.3) and closed.reached_goal
    at_position = [ObjectDetectionStatus.AT_REQUESTED_POSITION] * 3  # nothing between the fingers up here
    status = _hand_status(ros_node, spin_until, lambda st: ObjectDetectionStatus.MOVING not in _finger_codes(st))
    assert _finger_codes(status) == at_position
    assert min(status.finger_a_position, status.finger_b_position, status.finger_c_position) > 128
    wide = spin_until.call(ros_node, mode, ChangeGraspingMode.Request(mode=GraspingMode(mode=GraspingMode.WIDE)), 20)
    assert wide.success  # the hand re-opens on a mode change
    status = _hand_status(ros_node, spin_until)
    assert status.mode.mode == GraspingMode.WIDE and status.finger_a_position < 20 and status.scissor_position == 255
    opened = _call_action(ros_node, spin_until, hand, _grip(0.0, 0.0))
    assert opened.reached_goal and opened.position < 0.05
    assert proc.poll() is None  # still running after every bad command
    reset = scene_call(command=SceneCommand.Request.RESET)
    assert reset.success and not reset.object_ids


def test_arm_and_gripper_grasp_a_box_through_the_node(start_node, ros_node, spin_until):
    from cassl_base import grasp_pose
    from cassl_base.workcell import TABLE_HEIGHT
    from cassl_sim.world import SimWorld

    proc, arm, hand, scene = start_sim_with_clients(start_node, ros_node)
    _place_box(ros_node, spin_until, scene)
    top = TABLE_HEIGHT + 0.05
    ik_world = SimWorld(seed=0, use_egl=False, include_head=False)  # IK only, in the test process
    try:
        position, quat = grasp_pose.grasp_pose(0.63, 0.0, top, TABLE_HEIGHT, 0.5, 0.0, 0.0, 0.0)
        q_goal = ik_world.ik(position, quat)
        q_pre = ik_world.ik(position + [0, 0, 0.12], quat, seed_q=q_goal)
        q_up = ik_world.ik(position + [0, 0, 0.2], quat, seed_q=q_goal)
    finally:
        ik_world.close()
    approach = _trajectory([(2.5, q_pre), (3.5, q_goal)])
    res = _call_action(ros_node, spin_until, arm, FollowJointTrajectory.Goal(trajectory=approach))
    assert res.error_code == FJT.SUCCESSFUL, res.error_string
    closed = _call_action(ros_node, spin_until, hand, _grip(1.0, 25 / 45))  # 40 N in basic mode
    assert not closed.reached_goal  # the fingers stopped on the box
    codes = _finger_codes(_hand_status(ros_node, spin_until))
    assert codes.count(ObjectDetectionStatus.OBJECT_DETECTED_CLOSING) >= 2, codes
    lift = _call_action(ros_node, spin_until, arm, FollowJointTrajectory.Goal(trajectory=_trajectory([(1.0, q_up)])))
    assert lift.error_code == FJT.SUCCESSFUL, lift.error_string
    unknown = spin_until.call(ros_node, scene, SceneCommand.Request(command=SceneCommand.Request.CLEAR + 99), 20)
    assert not unknown.success  # unknown command
    assert proc.poll() is None


@pytest.mark.parametrize("use_egl", [True, False])
def test_object_placed_through_the_scene_service_appears_in_the_images(use_egl, start_node, ros_node, spin_until):
    """Bodies must be created on the thread that renders, or the EGL renderer never draws them."""
    import numpy as np

    from cassl_base.image_conversion import from_image_msg

    start_sim(start_node, use_egl=use_egl, real_time_factor=0.0, camera_rate=10.0)
    frames: list[Image] = []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", frames.append, 5)
    scene = ros_node.create_client(SceneCommand, "/sim/scene")
    assert scene.wait_for_service(timeout_sec=40) and spin_until(ros_node, lambda: len(frames) >= 2, 40)
    empty = from_image_msg(frames[-1]).astype(int)
    place = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=["rand_010"], seed=3)
    assert spin_until.call(ros_node, scene, place, 30).success
    frames.clear()
    assert spin_until(ros_node, lambda: len(frames) >= 3, 40)
    changed = (np.abs(from_image_msg(frames[-1]).astype(int) - empty).sum(axis=-1) > 30).sum()
    assert changed > 500, f"the placed object changed only {changed} pixels"


def _box_grasp_joints():
    """Joint positions 12 cm above and at the table (h_G = 0) over a 5 cm box at (0.63, 0), hand down."""
    from cassl_base import grasp_pose
    from cassl_base.workcell import TABLE_HEIGHT
    from cassl_sim.world import SimWorld

    ik_world = SimWorld(seed=0, use_egl=False, include_head=False)  # IK only, in the test process
    try:
        position, quat = grasp_pose.grasp_pose(0.63, 0.0, TABLE_HEIGHT + 0.05, TABLE_HEIGHT, 0.0, 0.0, 0.0, 0.0)
        q_low = ik_world.ik(position, quat)
        q_pre = ik_world.ik(position + [0, 0, 0.12], quat, seed_q=q_low)
    finally:
        ik_world.close()
    return q_pre, q_low


def _place_box(ros_node, spin_until, scene):
    """The 5 cm box at (0.63, 0), square to base_link."""
    from geometry_msgs.msg import Pose

    pose = Pose()
    pose.position.x, pose.position.y, pose.orientation.w = 0.63, 0.0, 1.0
    place = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=["box_05x05x05"], poses=[pose])
    assert spin_until.call(ros_node, scene, place, 20).success


def test_fast_forwarded_guarded_approach_stops_on_the_box_and_pauses_the_camera(start_node, ros_node, spin_until):
    start_node("sim_world", CONFIG, parameters={"fast_forward_motions": True, "kinematic_free_space": True,
                                                "camera_rate": 5.0})  # the first move is kinematic: one sim call
    frames: list[float] = []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", lambda m: frames.append(_t(m.header.stamp)), 50)
    arm = ActionClient(ros_node, ExecuteTrajectory, "/guarded_move")  # it says where the arm stopped
    scene = ros_node.create_client(SceneCommand, "/sim/scene")
    assert arm.wait_for_server(timeout_sec=30) and scene.wait_for_service(timeout_sec=10)
    _place_box(ros_node, spin_until, scene)
    q_pre, q_low = _box_grasp_joints()
    to_pre = _call_action(ros_node, spin_until, arm, ExecuteTrajectory.Goal(trajectory=_trajectory([(3.0, q_pre)])))
    assert to_pre.error_code == ExecuteTrajectory.Goal.ERROR_NONE, to_pre.message
    end_of_first = _t(to_pre.final_state.header.stamp)
    down = ExecuteTrajectory.Goal(trajectory=_trajectory([(0.0, q_pre), (1.0, q_low)]), stop_on_contact=True)
    stopped = _call_action(ros_node, spin_until, arm, down)
    assert stopped.error_code == ExecuteTrajectory.Goal.ERROR_NONE and stopped.message == "stopped on contact"
    assert stopped.contact
    # the 3 s move ended at least 3 s after its start; no frame is stamped inside it (5 Hz would give ~15)
    assert spin_until(ros_node, lambda: any(t > end_of_first for t in frames), 20)
    inside = [t for t in frames if end_of_first - 3.0 < t < end_of_first]
    assert not inside, inside
    # when a goal ends, the camera's period (0.2 s) starts again: no frame is owed for the skipped time
    assert min(t for t in frames if t > end_of_first) >= end_of_first + 0.2 - 0.01, frames


def test_placing_an_object_restarts_the_camera_schedule(start_node, ros_node, spin_until):
    start_node("sim_world", CONFIG, parameters={"camera_rate": 0.1})  # a frame every 10 s of sim time
    frames: list[float] = []
    ros_node.create_subscription(Image, "/head_camera/rgb/image_raw", lambda m: frames.append(_t(m.header.stamp)), 5)
    scene = ros_node.create_client(SceneCommand, "/sim/scene")
    assert scene.wait_for_service(timeout_sec=30) and spin_until(ros_node, lambda: len(frames) >= 1, 30)
    _place_box(ros_node, spin_until, scene)
    assert spin_until(ros_node, lambda: len(frames) >= 2, 20)
    assert frames[1] - frames[0] < 5.0, frames  # the next frame of the old schedule was 10 s after the first
    query = SceneCommand.Request(command=SceneCommand.Request.PLACE)  # no object: it answers with the scene
    assert spin_until.call(ros_node, scene, query, 20).success
    assert not spin_until(ros_node, lambda: len(frames) > 2, 3), frames  # a query changes nothing to see
