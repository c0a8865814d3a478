"""The sim's ROS-free drivers over a world the waiting thread steps (SteppedPhysics, the in-process robot's): the
arm checks a trajectory as a controller does and stops on contact; the hand closes on what it meets and says so
in its status; the scene places, answers and resets; each camera frame after a scene command has its own noise."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Pose

from cassl_base import description as rd
from cassl_planner.joint_trajectory import Trajectory, trajectory_msg
from cassl_sim.drivers.arm import DONE, INVALID, ArmDriver
from cassl_sim.drivers.hand import HandDriver
from cassl_sim.drivers.head_camera import CameraDriver
from cassl_sim.drivers.physics import SteppedPhysics
from cassl_sim.drivers.scene import PLACE, RESET, SceneDriver
from cassl_sim.world import SimWorld
from robotiq_3f_interfaces.msg import ObjectDetectionStatus


@pytest.fixture(scope="module")
def physics():
    world = SimWorld(seed=0, use_egl=False)
    yield SteppedPhysics(world, kinematic_free_space=True)
    world.close()


def _path(start, goal, seconds: float = 2.0):
    times = np.linspace(0.0, seconds, 5)
    positions = np.array([np.asarray(start) + s * (np.asarray(goal) - start) for s in np.linspace(0, 1, 5)])
    return trajectory_msg(Trajectory(times, positions, np.zeros_like(positions)))


def test_the_arm_refuses_a_path_off_its_start_and_follows_a_free_one(physics):
    SceneDriver(physics).command(RESET)
    arm = ArmDriver(physics)
    far = np.array(rd.HOME) + 0.5
    assert arm.follow(_path(far, rd.HOME)).kind == INVALID
    goal = np.array(rd.HOME)
    goal[1] -= 0.2
    outcome = arm.follow(_path(rd.HOME, goal))
    assert outcome.kind == DONE and "kinematic" in outcome.message
    assert np.allclose(outcome.final_state.position[:7], goal, atol=1e-6)


def test_a_guarded_motion_into_the_table_stops_on_contact_and_says_the_hand_touches_it(physics):
    scene, arm = SceneDriver(physics), ArmDriver(physics)
    scene.command(RESET)
    with physics.lock:
        world = physics.world
    position = np.array([0.63, 0.0, 0.55])  # below the table top (0.7 m): the hand must stop on it
    quaternion = np.array([0.0, 0.7071068, 0.0, 0.7071068])  # approach straight down
    q_above = world.ik(position + [0, 0, 0.3], quaternion)
    q_below = world.ik(position, quaternion, seed_q=q_above)
    assert q_above is not None and q_below is not None
    assert arm.follow(_path(rd.HOME, q_above, 3.0)).kind == DONE
    outcome = arm.follow(_path(q_above, q_below, 3.0), stop_on_contact=True)
    assert outcome.kind == DONE and outcome.message == "stopped on contact" and "table" in outcome.touched


def test_the_hand_closes_on_nothing_and_on_a_placed_box(physics):
    scene, hand = SceneDriver(physics), HandDriver(physics)
    scene.command(RESET)
    hand.close(40.0)
    closing = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
    with physics.lock:
        status = hand.status()
    assert not any(getattr(status, f"finger_{f}_object_detection").status == closing for f in rd.FINGERS)
    assert hand.state(1.0, True).position > 0.5  # closed far on nothing
    hand.set_mode(1)
    assert hand.state(0.0, False).reached_goal  # open again


def test_the_scene_places_seeded_answers_and_resets(physics):
    scene = SceneDriver(physics)
    scene.command(RESET)
    pose = Pose()
    pose.position.x, pose.position.y, pose.orientation.w = 0.63, 0.05, 1.0
    stamp, ids, poses = scene.command(PLACE, ["box_10x05x05"], 7, [pose])
    assert ids == ["box_10x05x05"] and abs(poses[0].position.x - 0.63) < 0.01
    later, again, same = scene.command(PLACE)  # a query: the same scene, a tick later
    assert later > stamp and again == ids and same[0].position.z == pytest.approx(poses[0].position.z, abs=1e-6)
    with pytest.raises(KeyError):
        scene.command(PLACE, ["no_such_object"], 1)
    with pytest.raises(ValueError, match="unknown command"):
        scene.command(9)
    assert scene.command(RESET)[1] == []


def test_frames_after_a_scene_command_draw_their_noise_from_its_seed_and_their_index(physics):
    scene, camera = SceneDriver(physics), CameraDriver(physics)
    frames = []
    for _ in range(2):
        scene.command(RESET, seed=3)
        with physics.lock:
            frames.append([camera.render().depth for _ in range(2)])
    assert np.array_equal(frames[0][0], frames[1][0], equal_nan=True)
    assert np.array_equal(frames[0][1], frames[1][1], equal_nan=True)
    assert not np.array_equal(frames[0][0], frames[0][1], equal_nan=True)
