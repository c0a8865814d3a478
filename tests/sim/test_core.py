"""Core sim tests (no ROS): robot model, grasp physics, seeding, camera."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from cassl.experiment.objects import object_splits
from cassl_base import description as rd
from cassl_base import grasp_pose
from cassl_base.workcell import TABLE_CENTER, TABLE_HEIGHT, TABLE_SIZE, canonical_yaw
from cassl_sim import camera, objects, trial
from cassl_sim import world as world_module
from cassl_sim.world import SimWorld

X, Y = 0.63, 0.0


@pytest.fixture(scope="module")
def world():
    w = SimWorld(seed=1, use_egl=False, include_head=False)
    yield w
    w.close()


def grasp(w: SimWorld, spec, mode=1, force=40.0, h=0.5, theta=0.0, dz=0.0, shake=False):
    w.clear_objects()
    w.reset_robot()
    placed = w.place(spec, X, Y, 0.0, random_tilt=False)
    pos, quat = grasp_pose.grasp_pose(X, Y, w.object_top(placed), TABLE_HEIGHT, h, 0.0, 0.0, theta)
    pos[2] += dz
    return trial.run_trial(w, placed, pos, quat, mode, force, shake=shake)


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


def test_good_top_grasp_succeeds_and_too_high_fails(world):
    box = objects.primitive("test_box", "box", (0.05, 0.05, 0.05), mass=0.2, friction=0.8)
    good = grasp(world, box)
    assert good.success, good
    assert good.fingers_on_object == ["a", "b", "c"]
    assert good.object_lift > 0.1
    high = grasp(world, box, dz=0.05)
    assert not high.success
    assert high.outcome == trial.MISSED


def test_heavy_slippery_object_needs_force(world):
    heavy = objects.primitive("test_heavy", "box", (0.05, 0.05, 0.08), mass=0.6, friction=0.2)
    strong = grasp(world, heavy, force=60.0, shake=True)
    assert strong.success, strong
    weak = grasp(world, heavy, force=15.0)
    assert weak.outcome == trial.SLIPPED, weak


def test_pinch_beats_wide_on_thin_object(world):
    thin = objects.primitive("test_thin", "box", (0.02, 0.05, 0.08), mass=0.05, friction=0.6)
    thetas = np.linspace(-math.pi, math.pi, 6, endpoint=False)
    pinch = sum(grasp(world, thin, mode=0, h=0.3, theta=float(t)).success for t in thetas)
    wide = sum(grasp(world, thin, mode=2, h=0.3, theta=float(t)).success for t in thetas)
    assert pinch > wide, (pinch, wide)


def test_same_seed_same_outcome():
    outcomes = []
    for _ in range(2):
        w = SimWorld(seed=7, use_egl=False, include_head=False)
        try:
            rng = np.random.default_rng(3)
            run = []
            for object_id in objects.splits()["set_a"][:3]:
                w.clear_objects()
                w.reset_robot()
                placed = w.place(objects.get(object_id))
                lo, hi = w.object_bounds(placed)
                pos, quat = grasp_pose.grasp_pose((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2], TABLE_HEIGHT,
                                                  rng.uniform(0.2, 0.6), 0.0, 0.0, rng.uniform(-3, 3))
                r = trial.run_trial(w, placed, pos, quat, int(rng.integers(3)), float(rng.uniform(15, 60)))
                run.append((r.outcome, round(r.object_lift, 6), tuple(round(v, 6) for v in w.object_pose(placed)[0])))
            outcomes.append(run)
        finally:
            w.close()
    assert outcomes[0] == outcomes[1]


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


def test_a_world_rebuilt_after_many_objects_renders_and_grasps_as_a_fresh_one():
    """reset() builds the world anew every REBUILD_AFTER removed objects (PyBullet keeps removed bodies' shapes):
    what a trial sees and does there is what it sees and does in a fresh world, to the bit."""
    box = objects.primitive("filler", "box", (0.03, 0.03, 0.03), mass=0.05, friction=0.5)
    target = objects.get(objects.splits()["set_b"][1])

    def trial_in(w: SimWorld):
        w.reset()
        w.rng = np.random.default_rng(5)
        placed = w.place(target)
        frame = w.render(noise=False)
        pos, quat = grasp_pose.grasp_pose(*w.object_pose(placed)[0][:2], w.object_top(placed), TABLE_HEIGHT,
                                          0.5, 0.0, 0.0, 0.3)
        r = trial.run_trial(w, placed, pos, quat, 1, 40.0)
        return placed.body, frame, (r.outcome, r.detail, w.object_pose(placed), w.arm_positions())

    fresh, used = SimWorld(seed=3, use_egl=True), SimWorld(seed=3, use_egl=True)
    try:
        expected = trial_in(fresh)
        for _ in range(world_module.REBUILD_AFTER):
            used.clear_objects()
            used.place(box, X, Y, 0.0, random_tilt=False, settle=False)
        body, frame, result = trial_in(used)
        assert used.removed == 0 and body == expected[0]  # built anew: body ids start again
        assert np.array_equal(frame.rgb, expected[1].rgb) and np.array_equal(frame.depth, expected[1].depth)
        assert result == expected[2]
    finally:
        fresh.close()
        used.close()
