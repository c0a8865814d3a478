"""Time parameterisation stays on the path and within limits; grasp geometry follows the paper's formula."""

import math

import numpy as np

from cassl_base import description as rd
from cassl_base import grasp_pose as gp
from cassl_base.camera import Intrinsics
from cassl_base.description import camera_pose
from cassl_base.motion import LIFT_HEIGHT
from cassl_base.transforms import quaternion_matrix
from cassl_planner.chain import tcp_chain
from cassl_planner.grasp import grasp_motions, grasp_poses, grasp_poses_at_pixel, patch_point
from cassl_planner.ik import ArmIK
from cassl_planner.obstacles import detection_box
from cassl_planner.timing import parameterise


def test_parameterise_stays_on_the_segments_and_within_limits():
    waypoints = np.array([rd.HOME, [0.0] * 7, [0.5, 0.2, 0.0, 0.3, 0.0, 1.0, 0.0]])
    vmax, amax = np.array(rd.ARM_VELOCITY), np.full(7, 1.5)
    times, q, qd = parameterise(waypoints, vmax, amax, velocity_scale=0.8, dt=0.05)
    assert times[0] == 0 and np.all(np.diff(times) > 0)
    assert np.all(np.abs(qd) <= 0.8 * vmax + 1e-9)
    assert np.all(np.abs(np.diff(q, axis=0)) / np.diff(times)[:, None] <= 0.8 * vmax + 1e-9)
    accel = np.abs(np.diff(qd, axis=0)) / np.diff(times)[:, None]
    assert np.all(accel <= 1.5 + 1e-6)
    for w in waypoints:  # every waypoint is hit, at rest
        k = int(np.argmin(np.linalg.norm(q - w, axis=1)))
        assert np.allclose(q[k], w) and np.allclose(qd[k], 0)
    # every sample lies on one of the two segments
    for p in q:
        fractions = [np.dot(p - a, b - a) / np.dot(b - a, b - a) for a, b in zip(waypoints[:-1], waypoints[1:])]
        assert any(np.allclose(a + np.clip(f, 0, 1) * (b - a), p)
                   for f, a, b in zip(fractions, waypoints[:-1], waypoints[1:]))


def test_grasp_height_and_poses_follow_the_paper():
    poses = grasp_poses(0.62, 0.03, 0.80, 0.70, 0.25, math.radians(5), math.radians(-20), math.radians(90))
    assert np.allclose(poses.grasp, [0.62, 0.03, 0.25 * (0.80 - 0.70) + 0.70])
    approach = poses.rotation[:, 0]
    assert np.allclose(poses.pre_grasp, poses.grasp - approach * gp.PRE_GRASP_DISTANCE)
    assert np.allclose(poses.lift, poses.grasp + [0, 0, LIFT_HEIGHT])
    assert np.allclose(poses.rotation, gp.grasp_rotation(math.radians(90), math.radians(5), math.radians(-20)))
    assert np.allclose(quaternion_matrix(poses.quaternion), poses.rotation)
    line = poses.approach(4)
    assert np.allclose(line[0], poses.pre_grasp) and np.allclose(line[-1], poses.grasp)
    flat = grasp_poses(0.6, 0.0, 0.8, 0.7, 0.0, 0.0, 0.0, 0.0)
    assert np.allclose(flat.rotation[:, 0], [0, 0, -1])  # no tilt: straight down


def test_patch_point_round_trips_through_the_camera():
    intr = Intrinsics()
    cam_pos, cam_rot = camera_pose()
    point = np.array([0.63, -0.04, 0.76])
    optical = cam_rot.T @ (point - cam_pos)
    u, v = intr.project(optical)
    depth = np.full((intr.height, intr.width), np.nan, dtype=np.float32)
    depth[int(round(v)) - 2:int(round(v)) + 3, int(round(u)) - 2:int(round(u)) + 3] = optical[2]
    assert np.allclose(patch_point(u, v, depth, intr, cam_pos, cam_rot, 0.0), point, atol=2e-3)
    assert np.allclose(patch_point(u, v, None, intr, cam_pos, cam_rot, 0.76), point, atol=1e-9)
    poses = grasp_poses_at_pixel(u, v, depth, intr, cam_pos, cam_rot, 0.80, 0.70, 1.0, 0.0, 0.0, 0.0)
    assert np.allclose(poses.grasp[:2], point[:2], atol=2e-3) and math.isclose(poses.grasp[2], 0.80)


def test_detection_box_covers_the_object():
    intr = Intrinsics()
    cam_pos, cam_rot = camera_pose()
    lo, hi = np.array([0.60, -0.03, 0.70]), np.array([0.66, 0.03, 0.78])
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv = intr.project((corners - cam_pos) @ cam_rot)
    u0, v0 = np.floor(uv.min(0)).astype(int)
    u1, v1 = np.ceil(uv.max(0)).astype(int)
    box = detection_box("0", (int(u0), int(v0), int(u1 - u0), int(v1 - v0)), 0.78, 0.70, intr, cam_pos, cam_rot)
    c, h = np.array(box.centre), np.array(box.half_extents)
    assert np.all(c - h <= lo + 1e-9) and np.all(c + h >= hi - 1e-9)
    assert math.isclose(c[2] - h[2], 0.70) and np.all(h[:2] < 0.15)


def test_grasp_motions_follow_the_approach_and_lift_lines():
    poses = grasp_poses(0.62, 0.02, 0.78, 0.70, 0.5, math.radians(5), math.radians(15), math.radians(40))
    ik = ArmIK()
    q_pre = ik.solve(poses.pre_grasp, poses.rotation, np.random.default_rng(0), seed=rd.HOME).q
    approach, lift = grasp_motions(ik, poses, q_pre, steps=6)
    for waypoints, line in ((approach, poses.approach(6)), (lift, poses.lift_line(6))):
        assert len(waypoints) == 7
        for q, p in zip(waypoints, line):
            pos, rot = tcp_chain().pose(q)
            assert np.linalg.norm(pos - p) < 1e-3 and np.allclose(rot, poses.rotation, atol=0.01)



def test_a_lift_by_the_shoulder_stops_at_its_limit(monkeypatch):
    from cassl_planner import cartesian

    monkeypatch.setattr(cartesian, "tcp_line", lambda *args: None)  # no straight line up from here
    ik = ArmIK()
    for shoulder in (0.5, rd.ARM_LOWER[1] + 0.1):
        q = np.array(rd.HOME, dtype=float)
        q[1] = shoulder
        top = cartesian.lift(ik, q).positions[-1]
        assert top[1] == max(shoulder - cartesian.SHOULDER_LIFT, rd.ARM_LOWER[1])
        assert np.array_equal(np.delete(top, 1), np.delete(q, 1))
