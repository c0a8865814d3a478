"""The planner node over DDS: plans, rejects bad requests and keeps serving, switches planner at run time,
and exits 0 without an abort, alone and under the launcher."""

import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import RegionOfInterest

from cassl.launch.launcher import die_with_parent
from cassl_base import description as rd
from cassl_base import grasp_pose as gp
from cassl_base.camera import Intrinsics
from cassl_base.description import camera_pose
from cassl_msgs.msg import DetectedObject, DetectedObjects
from cassl_msgs.srv import PlanArm
from cassl_planner.collision import CollisionWorld
from cassl_planner.obstacles import detection_box

CONFIG = Path(__file__).resolve().parents[2] / "config"
ABORTS = ("free()", "Aborted", "core dumped", "Segmentation fault", "terminate called")


def _ready(node, spin_until, client):
    assert spin_until(node, client.service_is_ready, 30), "service not up"
    # service_is_ready() sees the server's request reader; a response sent before its writer matches our
    # reader is dropped: let discovery settle.
    spin_until(node, lambda: False, 1.0)
    return client


def _call(node, spin_until, client, request, timeout=20.0):
    return spin_until.call(node, client, request, timeout)  # the calls here are idempotent


def _detection(i: int, lo, hi) -> DetectedObject:
    """A detection of the box lo..hi (base_link) as perception would report it."""
    intr, (pos, rot) = Intrinsics(), camera_pose()
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv = intr.project((corners - pos) @ rot)
    (u0, v0), (u1, v1) = np.floor(uv.min(0)).astype(int), np.ceil(uv.max(0)).astype(int)
    obj = DetectedObject(id=i, mask_area=int((u1 - u0) * (v1 - v0)), height_pc=float(hi[2]), table_height=0.70)
    obj.bbox = RegionOfInterest(x_offset=int(u0), y_offset=int(v0), width=int(u1 - u0), height=int(v1 - v0))
    obj.centroid.x, obj.centroid.y, obj.centroid.z = ((np.array(lo) + hi) / 2).tolist()
    return obj


def _grasp_request(budget: float = 3.0) -> PlanArm.Request:
    req = PlanArm.Request()
    req.start.name = list(rd.ARM_JOINTS) + ["finger_a_proximal_joint"]  # a full /joint_states is fine
    req.start.position = list(rd.HOME) + [0.0]
    position, quaternion = gp.grasp_pose(0.62, 0.0, 0.78, 0.70, 0.5, 0.0, math.radians(10), math.radians(30))
    pre = position - gp.approach_axis(quaternion) * gp.PRE_GRASP_DISTANCE
    req.goal_pose.header.frame_id = "base_link"
    req.goal_pose.pose.position.x, req.goal_pose.pose.position.y, req.goal_pose.pose.position.z = pre.tolist()
    o = req.goal_pose.pose.orientation
    o.x, o.y, o.z, o.w = quaternion
    req.obstacles = DetectedObjects(objects=[_detection(0, (0.595, -0.025, 0.70), (0.645, 0.025, 0.78)),
                                             _detection(1, (0.60, 0.16, 0.70), (0.66, 0.22, 0.80))])
    req.allowed_contacts = ["0"]
    req.time_budget = budget
    return req


def _check_dense(req: PlanArm.Request, traj) -> None:
    assert list(traj.joint_names) == list(rd.ARM_JOINTS)
    q = np.array([p.positions for p in traj.points])
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in traj.points])
    assert np.allclose(q[0], rd.HOME) and t[0] == 0 and np.all(np.diff(t) > 0)
    assert np.all(np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None] <= np.array(rd.ARM_VELOCITY) + 1e-6)
    world = CollisionWorld(margin=0.0)
    intr, cam = Intrinsics(), camera_pose()
    boxes = [detection_box(str(o.id), (o.bbox.x_offset, o.bbox.y_offset, o.bbox.width, o.bbox.height), o.height_pc,
                           o.table_height, intr, *cam, 0.01) for o in req.obstacles.objects]
    world.set_obstacles(boxes, set(req.allowed_contacts))
    assert all(world.segment_free(a, b, 0.004) for a, b in zip(q[:-1], q[1:]))
    world.close()


def _stop(process, start_node) -> str:
    os.killpg(process.pid, signal.SIGINT)
    assert process.wait(15) == 0
    out = start_node.output(process)
    assert not any(a in out for a in ABORTS), out
    return out


def test_planner_node_plans_rejects_bad_requests_and_exits_cleanly(start_node, ros_node, spin_until):
    process = start_node("planner", params_file=CONFIG / "planner.yaml")
    client = _ready(ros_node, spin_until, ros_node.create_client(PlanArm, "/planner/plan"))
    good = _grasp_request()
    res = _call(ros_node, spin_until, client, good)
    assert res.result == PlanArm.Request.RESULT_OK, res.message
    assert res.message.startswith("EST") and res.planning_time < good.time_budget + 0.5
    _check_dense(good, res.trajectory)

    nan = _grasp_request()
    nan.start.position = [math.nan] + list(rd.HOME)[1:] + [0.0]
    short = _grasp_request()
    short.start.name, short.start.position = list(rd.ARM_JOINTS)[:6], list(rd.HOME)[:6]
    joints = _grasp_request()
    joints.goal_joints = [0.0] * 5
    frame = _grasp_request()
    frame.goal_pose.header.frame_id = "map"
    for req, text in ((nan, "non-finite"), (short, "lacks arm joints"), (joints, "expected 7"), (frame, "base_link")):
        res = _call(ros_node, spin_until, client, req)
        assert res.result == PlanArm.Request.RESULT_INVALID_REQUEST and text in res.message, res.message
        assert len(res.trajectory.points) == 0

    inside = _grasp_request(budget=1.0)
    inside.goal_pose.pose.position.z = 0.66  # inside the table top
    t0 = time.monotonic()
    res = _call(ros_node, spin_until, client, inside)
    assert res.result in (PlanArm.Request.RESULT_UNREACHABLE, PlanArm.Request.RESULT_GOAL_IN_COLLISION), res.message
    assert time.monotonic() - t0 < 3.0

    params = _ready(ros_node, spin_until, ros_node.create_client(SetParameters, "/planner/set_parameters"))
    value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="RRTConnect")
    answer = _call(ros_node, spin_until, params, SetParameters.Request(parameters=[Parameter(name="planner",
                                                                                             value=value)]))
    assert answer.results[0].successful
    res = _call(ros_node, spin_until, client, _grasp_request())
    assert res.result == PlanArm.Request.RESULT_OK and res.message.startswith("RRTConnect"), res.message
    _stop(process, start_node)


def test_bad_planner_parameter_exits_2(start_node):
    process = start_node("planner", parameters={"planner": "NoSuchPlanner"})
    assert process.wait(30) == 2
    assert "unknown planner" in start_node.output(process)


def test_planner_and_perception_stop_cleanly_under_the_launcher(tmp_path, ros_env):
    graph = tmp_path / "graph.yaml"
    graph.write_text(yaml.safe_dump({"nodes": [
        {"name": "perception", "node": "perception", "params": str(CONFIG / "perception.yaml")},
        {"name": "planner", "node": "planner", "params": str(CONFIG / "planner.yaml")}]}))
    launch = subprocess.Popen([sys.executable, "-m", "cassl.cli", "launch", str(graph), "--run-dir",
                               str(tmp_path / "run")], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, start_new_session=True, preexec_fn=die_with_parent)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(launch.stdout.readline, "")), daemon=True)
    reader.start()  # the deadline holds even when the launcher prints nothing
    deadline = time.monotonic() + 60
    up = lambda: any("planner up" in line for line in list(lines))  # noqa: E731
    while time.monotonic() < deadline and launch.poll() is None and not up():
        time.sleep(0.1)
    assert any("planner up" in line for line in list(lines)), "".join(lines)
    launch.send_signal(signal.SIGINT)
    launch.wait(30)
    reader.join(10)  # every line read before looking at them
    text = "".join(lines)
    assert launch.returncode == 0, text
    assert "stopped planner (exit code 0)" in text and "stopped perception (exit code 0)" in text, text
    assert not any(a in text for a in ABORTS), text
