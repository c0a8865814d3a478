"""Perception, planner and the simulated robot together over DDS: the sim's camera feeds perception, a
placed object is detected, a pre-grasp over it is planned around it and executed by the sim's arm
(control_msgs/FollowJointTrajectory), and the straight approach (IK waypoints) runs as a guarded move."""

from pathlib import Path

import numpy as np
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from cassl_base import description as rd
from cassl_base.transforms import quaternion_matrix
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.msg import DetectedObjects
from cassl_msgs.srv import PlanArm, SceneCommand
from cassl_planner.grasp import grasp_motions, grasp_poses
from cassl_planner.ik import ArmIK
from cassl_planner.timing import parameterise
from control_msgs.action import FollowJointTrajectory

CONFIG = Path(__file__).resolve().parents[2] / "config"
BOX = np.array([0.06, 0.04, 0.08])  # box_06x04x08's extents


def _wait(node, spin_until, future, timeout=30.0):
    assert spin_until(node, future.done, timeout), "no answer"
    return future.result()


def _execute(node, spin_until, client, goal):
    handle = _wait(node, spin_until, client.send_goal_async(goal))
    assert handle.accepted
    return _wait(node, spin_until, handle.get_result_async(), 60).result


def _trajectory(times, positions, velocities) -> JointTrajectory:
    traj = JointTrajectory(joint_names=list(rd.ARM_JOINTS))
    for t, q, qd in zip(times, positions, velocities):
        point = JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist())
        point.time_from_start.sec, point.time_from_start.nanosec = int(t), int(round((t % 1) * 1e9)) % 10**9
        traj.points.append(point)
    return traj


def test_detect_plan_and_execute_a_pre_grasp_in_the_sim(start_node, ros_node, spin_until):
    # use_egl false: with EGL, objects placed through /sim/scene did not show in the sim's images (reported)
    sim = start_node("sim_world", CONFIG / "sim.yaml", parameters={"camera_rate": 5.0, "seed": 2, "use_egl": False})
    perception = start_node("perception", CONFIG / "perception.yaml")
    planner = start_node("planner", CONFIG / "planner.yaml")
    detections: list[DetectedObjects] = []
    joints: list[JointState] = []
    ros_node.create_subscription(DetectedObjects, "/perception/objects", detections.append, 10)
    ros_node.create_subscription(JointState, "/joint_states", joints.append, 10)
    scene = ros_node.create_client(SceneCommand, "/sim/scene")
    plan = ros_node.create_client(PlanArm, "/planner/plan")
    arm = ActionClient(ros_node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    guarded = ActionClient(ros_node, ExecuteTrajectory, "/guarded_move")
    logs = lambda: "\n".join(start_node.output(p) for p in (sim, perception, planner))  # noqa: E731
    assert spin_until(ros_node, lambda: len(detections) > 0, 60), logs()  # background learned, frames flow
    assert all(not m.objects for m in detections), "false detection on the empty table"
    assert spin_until(ros_node, lambda: scene.service_is_ready() and plan.service_is_ready(), 30)
    assert arm.wait_for_server(timeout_sec=30) and guarded.wait_for_server(timeout_sec=10)
    spin_until(ros_node, lambda: False, 1.0)

    placed = spin_until.call(ros_node, scene, SceneCommand.Request(  # idempotent: sent again if unanswered
        command=SceneCommand.Request.PLACE, object_ids=["box_06x04x08"], seed=3), 30)
    assert placed.success, placed.message
    detections.clear()
    assert spin_until(ros_node, lambda: len([m for m in detections if m.objects]) >= 2, 30), logs()
    obj = [m for m in detections if m.objects][-1].objects[0]
    pose = placed.poses[0]
    o = pose.orientation
    top = pose.position.z + 0.5 * np.abs(quaternion_matrix([o.x, o.y, o.z, o.w])[2]) @ BOX  # the box's highest corner
    assert abs(obj.height_pc - top) < 0.015 and abs(obj.table_height - 0.70) < 0.005
    assert np.hypot(obj.centroid.x - pose.position.x, obj.centroid.y - pose.position.y) < 0.03

    poses = grasp_poses(obj.centroid.x, obj.centroid.y, obj.height_pc, obj.table_height, 0.5, 0.0, 0.0, 0.0)
    request = PlanArm.Request(start=joints[-1], obstacles=[m for m in detections if m.objects][-1],
                              allowed_contacts=["0"], time_budget=3.0)
    request.goal_pose.header.frame_id = "base_link"
    p, o = request.goal_pose.pose.position, request.goal_pose.pose.orientation
    p.x, p.y, p.z = poses.pre_grasp.tolist()
    o.x, o.y, o.z, o.w = poses.quaternion
    answer = spin_until.call(ros_node, plan, request, 30)  # a seeded plan: the same answer if sent again
    assert answer.result == PlanArm.Request.RESULT_OK, answer.message
    done = _execute(ros_node, spin_until, arm, FollowJointTrajectory.Goal(trajectory=answer.trajectory))
    assert done.error_code == FollowJointTrajectory.Result.SUCCESSFUL, done.error_string
    seen = len(joints)
    assert spin_until(ros_node, lambda: len(joints) > seen + 1, 10)  # joint states published after the result
    q_pre = np.array([joints[-1].position[list(joints[-1].name).index(j)] for j in rd.ARM_JOINTS])
    assert np.allclose(q_pre, answer.trajectory.points[-1].positions, atol=0.05)

    motions = grasp_motions(ArmIK(), poses, answer.trajectory.points[-1].positions)
    assert motions is not None
    approach = _trajectory(*parameterise(motions[0], rd.ARM_VELOCITY, [1.0] * 7, velocity_scale=0.2))
    done = _execute(ros_node, spin_until, guarded, ExecuteTrajectory.Goal(trajectory=approach, stop_on_contact=True))
    assert done.error_code == ExecuteTrajectory.Goal.ERROR_NONE, done.message
