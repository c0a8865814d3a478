"""Core sim tests (no ROS): robot model, seeding, camera, and grasp physics through the one trial."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet
import pytest

from cassl.experiment.objects import object_splits
from cassl_base import description as rd
from cassl_base import grasp_pose
from cassl_base.workcell import TABLE_CENTER, TABLE_HEIGHT, TABLE_SIZE, canonical_yaw
from cassl_sim import camera, objects
from cassl_sim.world import SimWorld

PROBE = Path(__file__).with_name("grasp_probe.py")


def test_urdf_joints_and_limits(tmp_path):
    pb = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(rd.write_urdf(tmp_path / "r.urdf")), useFixedBase=True, physicsClientId=pb)
        infos = [pybullet.getJointInfo(body, i, physicsClientId=pb) for i in range(pybullet.getNumJoints(body, pb))]
        movable = {i[1].decode(): (i[8], i[9], i[11]) for i in infos if i[2] == pybullet.JOINT_REVOLUTE}
        assert set(movable) == set(rd.ARM_JOINTS) | set(rd.GRIPPER_JOINTS)
        for k, name in enumerate(rd.ARM_JOINTS):
            assert movable[name] == pytest.approx((rd.ARM_LOWER[k], rd.ARM_UPPER[k], rd.ARM_VELOCITY[k]))
        links = {i[12].decode() for i in infos}
        assert {rd.CAMERA_FRAME, rd.TCP_FRAME, "gripper_link"} <= links
    finally:
        pybullet.disconnect(pb)
    assert rd.wrap_to_limits([0, 0, 7.0, 0, 0, 0, 0])[2] == pytest.approx(7.0 - 2 * math.pi)
    assert rd.wrap_to_limits([3.0, 0, 0, 0, 0, 0, 0]) is None


def test_grasp_pose_geometry():
    pos, quat = grasp_pose.grasp_pose(0.6, 0.1, 0.8, 0.7, 0.25, 0.0, 0.0, 0.0)
    assert pos == pytest.approx([0.6, 0.1, 0.725])
    assert grasp_pose.approach_axis(quat) == pytest.approx([0, 0, -1], abs=1e-9)
    tilted = grasp_pose.approach_axis(grasp_pose.grasp_pose(0, 0, 1, 0, 1, 0.0, math.radians(30), 1.0)[1])
    assert math.degrees(math.acos(-tilted[2])) == pytest.approx(30.0)


def test_splits_are_fixed_and_disjoint():
    s = objects.splits()
    assert (len(s["set_a"]), len(s["set_b"]), len(s["set_c"])) == (10, 10, 20)
    assert set(s["set_a"]) <= set(s["train"])
    assert not (set(s["set_b"]) | set(s["set_c"])) & set(s["train"])
    assert not set(s["set_b"]) & set(s["set_c"])
    for object_id in s["set_a"] + s["set_c"]:
        spec = objects.get(object_id)
        assert objects.SIZE_RANGE[0] - 1e-9 <= max(spec.extents) <= objects.SIZE_RANGE[1] + 1e-9
    assert canonical_yaw("E") == pytest.approx(-math.pi / 2)


def test_the_experiments_object_catalog_is_the_sims():
    """config/objects.yaml, which the orchestrator plans from without the sim, lists exactly the sim's splits."""
    catalog = object_splits()
    assert {name: catalog[name] for name in objects.splits()} == objects.splits()
    assert (catalog["A"], catalog["B"], catalog["C"]) == (catalog["set_a"], catalog["set_b"], catalog["set_c"])


@pytest.fixture(scope="module")
def head_world():
    w = SimWorld(seed=2, use_egl=True)
    yield w
    w.close()


def test_depth_at_table_matches_within_noise(head_world):
    head_world.clear_objects()
    frame = head_world.render(noise=True, with_segmentation=True)
    intr = head_world.intrinsics
    pos, rot = head_world.camera_pose()
    v, u = np.nonzero(frame.seg == head_world.table)
    assert len(u) > 10000
    rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u, float)], -1)
    # depth d along the optical axis hits the plane z = TABLE_HEIGHT where pos_z + d * (rot @ ray)_z = TABLE_HEIGHT
    world_rays = rays @ rot.T
    expected = (TABLE_HEIGHT - pos[2]) / world_rays[:, 2]
    hit = pos + expected[:, None] * world_rays
    inside = ((np.abs(hit[:, 0] - TABLE_CENTER[0]) < TABLE_SIZE[0] / 2 - 0.02)
              & (np.abs(hit[:, 1]) < TABLE_SIZE[1] / 2 - 0.02))
    measured = frame.depth[v, u].astype(float)
    ok = np.isfinite(measured) & inside
    err = measured[ok] - expected[ok]
    sigma = camera.depth_sigma(expected[ok])
    assert abs(np.mean(err)) < 0.002
    assert np.mean(np.abs(err) < 4 * sigma + camera.DEPTH_QUANTUM) > 0.99
    assert 0.3 * sigma.mean() < np.std(err) < 2 * sigma.mean() + camera.DEPTH_QUANTUM  # the noise is really there


def test_camera_info_projects_point_where_rendered(head_world):
    head_world.clear_objects()
    marker = objects.primitive("marker", "box", (0.02, 0.02, 0.02), mass=0.05, friction=0.5)
    placed = head_world.place(marker, 0.62, 0.07, 0.0, random_tilt=False)
    centre = np.array(head_world.object_pose(placed)[0])
    pos, rot = head_world.camera_pose()
    u, v = head_world.intrinsics.project(rot.T @ (centre - pos))
    frame = head_world.render(noise=False, with_segmentation=True)
    vs, us = np.nonzero(frame.seg == placed.body)
    assert len(us) > 20
    assert abs(us.mean() - u) < 1.5 and abs(vs.mean() - v) < 1.5
    assert frame.rgb.shape == (480, 640, 3) and frame.depth.dtype == np.float32


def test_frames_of_a_still_scene_are_one_render_each_with_its_own_noise(head_world):
    head_world.clear_objects()
    placed = head_world.place(objects.get(objects.splits()["set_b"][0]))
    a, b = head_world.render(rng=np.random.default_rng(1)), head_world.render(rng=np.random.default_rng(2))
    assert a.rgb is b.rgb and not a.rgb.flags.writeable  # one clean render, shared read-only
    assert not np.array_equal(a.depth, b.depth, equal_nan=True)  # each frame draws its own noise
    pos, rot = head_world.camera_pose()
    fresh = camera.with_noise(camera.render_clean(head_world.pb, pos, rot, head_world.intrinsics,
                                                  head_world.renderer), np.random.default_rng(1))
    assert np.array_equal(fresh.rgb, a.rgb) and np.array_equal(fresh.depth, a.depth, equal_nan=True)
    pose = head_world.object_pose(placed)
    head_world.pb.resetBasePositionAndOrientation(placed.body, [pose[0][0] + 0.05, *pose[0][1:]], pose[1])
    moved = head_world.render(rng=np.random.default_rng(1))
    assert moved.rgb is not a.rgb and not np.array_equal(moved.rgb, a.rgb)


def test_published_camera_extrinsics_match_the_world(head_world):
    pos, rot = head_world.camera_pose()
    pos_rd, rot_rd = rd.camera_pose()
    assert pos_rd == pytest.approx(pos, abs=1e-6)
    assert rot_rd == pytest.approx(rot, abs=1e-6)


@pytest.fixture(scope="module")
def grasps() -> dict:
    """The probe's grasps through the one trial (a process of its own: it builds OMPL planners)."""
    done = subprocess.run([sys.executable, str(PROBE)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_centre_grasp_of_a_small_box_holds(grasps):
    assert grasps["box"] == "success"


def test_a_weak_close_drops_what_a_strong_one_holds(grasps):
    assert (grasps["strong"], grasps["weak"]) == ("success", "slipped")


def test_pinch_beats_wide_on_a_thin_cylinder(grasps):
    pinch, wide = (sum(o == "success" for o in grasps[m]) for m in ("pinch", "wide"))
    assert pinch >= wide + 2, grasps
    assert "missed" in grasps["wide"]  # the wide spread's fingers pass beside it


def test_the_same_grasp_twice_sees_and_ends_the_same(grasps):
    first, second = grasps["repeat"]
    assert first == second


def test_a_world_rebuilt_after_many_objects_sees_and_grasps_as_a_fresh_one(grasps):
    """reset() builds the world anew every REBUILD_AFTER removed objects (PyBullet keeps removed bodies' shapes):
    what a trial sees and does there is what it does in the world before."""
    assert grasps["removed_after"] == 0
    assert grasps["rebuilt"] == grasps["repeat"][0]
