"""Forward kinematics from the URDF agree with PyBullet's; IK solves reachable poses within limits and
gives up on unreachable ones; the collision world sees the table, obstacles and allowed hand contacts."""

import math

import numpy as np
import pytest

from cassl_base import description as rd
from cassl_planner import collision
from cassl_planner.chain import chain_to, tcp_chain
from cassl_planner.collision import Box, CollisionWorld
from cassl_planner.ik import LOWER, UPPER, ArmIK, line_waypoints, rotation_error, wrap
from cassl_sim.world import SimWorld


@pytest.fixture(scope="module")
def sim():
    world = SimWorld(seed=0, use_egl=False)
    yield world
    world.close()


def test_forward_kinematics_match_pybullet(sim):
    rng = np.random.default_rng(0)
    for q in rng.uniform(LOWER, UPPER, (20, 7)):
        sim.set_arm(q)
        pos, rot = tcp_chain().pose(q)
        ref_pos, ref_rot = sim.tcp_pose()
        assert np.allclose(pos, ref_pos, atol=1e-6) and np.allclose(rot, ref_rot, atol=1e-6)
    ref_pos, ref_rot = sim.camera_pose()
    for pos, rot in (chain_to(rd.CAMERA_FRAME).pose(), rd.camera_pose()):  # the URDF's and the constants'
        assert np.allclose(pos, ref_pos, atol=1e-6) and np.allclose(rot, ref_rot, atol=1e-6)


def test_ik_reaches_sampled_poses_within_limits():
    rng = np.random.default_rng(1)
    ik = ArmIK()
    for q in rng.uniform(LOWER, UPPER, (15, 7)):
        pos, rot = tcp_chain().pose(q)
        result = ik.solve(pos, rot, rng, restarts=50)
        assert result.q is not None
        assert np.all(result.q >= LOWER) and np.all(result.q <= UPPER)
        got_pos, got_rot = tcp_chain().pose(result.q)
        assert np.linalg.norm(got_pos - pos) < 1e-3 and np.linalg.norm(rotation_error(got_rot, rot)) < 0.01


def test_ik_gives_up_on_an_unreachable_pose_within_its_limits():
    result = ArmIK().solve([2.5, 0.0, 1.0], np.eye(3), np.random.default_rng(0), restarts=5)
    assert result.q is None and result.attempts == 5 and result.seconds < 1.5 and result.rejected is None


def test_wrap_keeps_continuous_joints_in_range_and_clamps_the_others():
    q = wrap(np.array([2.0, 0.0, 3 * math.pi / 2, -3.0, -7.0, 0.0, 2 * math.pi + 0.1]))
    assert np.allclose(q, [UPPER[0], 0.0, -math.pi / 2, LOWER[3], -7.0 + 2 * math.pi, 0.0, 0.1])


def test_line_waypoints_follow_a_straight_line():
    rng = np.random.default_rng(2)
    ik = ArmIK()
    rot = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # pointing down
    start = ik.solve([0.62, 0.0, 0.9], rot, rng).q
    line = np.linspace([0.62, 0.0, 0.9], [0.62, 0.0, 0.78], 6)[1:]
    waypoints = line_waypoints(ik, start, line, rot)
    assert waypoints is not None and len(waypoints) == 6
    for q, p in zip(waypoints[1:], line):
        assert np.linalg.norm(tcp_chain().pose(q)[0] - p) < 1e-3


def test_collision_world_sees_table_obstacles_and_allowed_hand_contacts(sim):
    world = CollisionWorld(margin=0.0)
    rng = np.random.default_rng(3)
    samples = rng.uniform(LOWER, UPPER, (200, 7))
    for q in samples:  # the table agrees with the simulated world's own check
        assert ("table" in world.contacts(q)) == sim.in_collision(q)
    assert world.contacts(rd.HOME) == []
    tcp, rot = tcp_chain().pose(rd.HOME)
    palm = tuple(tcp - rot[:, 0] * (rd.TCP_OFFSET - rd.PALM_SIZE[0] / 2))
    world.set_obstacles([Box("7", palm, (0.02, 0.02, 0.02))])
    assert world.contacts(rd.HOME) == ["7"]
    world.set_obstacles([Box("7", palm, (0.02, 0.02, 0.02))], ignore_hand={"7"})
    assert world.contacts(rd.HOME) == []
    with pytest.raises(ValueError):
        world.set_obstacles([Box("table", (0, 0, 0), (1, 1, 1))])
    selfish = [q for q in samples if "self" in world.contacts(q)]
    assert selfish, "no sampled configuration touches the robot itself"
    static = [sim.link_index[n] for n in ("base_link", "torso_lift_link")]
    moving = [i for n, i in sim.link_index.items() if i >= sim.link_index["upperarm_roll_link"]
              and not n.startswith("head")]
    hand = [sim.link_index["gripper_link"]]
    upper = [sim.link_index[n] for n in ("shoulder_lift_link", "upperarm_roll_link")]
    for q in selfish[:5]:  # in the sim's own robot, the arm really touches its base, torso or upper arm
        sim.set_arm(q)
        assert any(sim.pb.getClosestPoints(sim.robot, sim.robot, 0.0, linkIndexA=a, linkIndexB=b)
                   for group_a, group_b in ((moving, static), (hand, upper)) for a in group_a for b in group_b)
    world.close()


def test_a_collision_world_loaded_anew_after_many_obstacles_answers_as_a_fresh_one():
    """Every REBUILD_AFTER box shapes the world is loaded anew (PyBullet keeps removed bodies' shapes): its answers
    are a fresh world's."""
    rng = np.random.default_rng(4)
    samples = rng.uniform(LOWER, UPPER, (100, 7))
    box = Box("obj", (0.6, 0.0, 0.75), (0.04, 0.05, 0.06))
    fresh, used = CollisionWorld(margin=0.01), CollisionWorld(margin=0.01)
    try:
        fresh.set_obstacles([box], ignore_hand={"obj"})
        expected = [fresh.contacts(q) for q in samples]
        first_static = used.static
        while used.shapes + len(used.static_names) <= collision.REBUILD_AFTER:
            used.set_obstacles([Box("obj", (0.6, rng.uniform(-0.2, 0.2), 0.75), (0.03, 0.03, 0.03))])
        used.set_obstacles([box], ignore_hand={"obj"})
        assert used.static == first_static  # loaded anew: the static body's id starts again
        assert [used.contacts(q) for q in samples] == expected
        assert any(expected) and not all(expected)
    finally:
        fresh.close()
        used.close()
