"""The sim's kinematic free-space motion follows the planner's path, not a straight line: with an obstacle on
the straight joint-space line from HOME to a goal, the straight line is stopped by it and the planned path
(planned around the same box) reaches the goal touching nothing. And a seeded plan is the same answer
whatever the planner process planned before."""

import numpy as np
from probe_client import grasp_request, run_probe

from cassl_base import description as rd
from cassl_planner.requests import OK
from cassl_sim.world import JointPath, PlacedObject, SimWorld

GOAL = [-0.179, -0.897, 0.337, 1.498, -0.246, 1.012, 0.221]  # the hand above the workspace, pointing down
WALL_CENTRE = (0.37, -0.26, 0.84)  # where the TCP passes halfway along the straight line HOME -> GOAL
WALL_HALF = (0.04, 0.04, 0.04)


def world_with_wall() -> SimWorld:
    world = SimWorld(0, use_egl=False)
    pb = world.pb
    body = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=WALL_HALF), -1, WALL_CENTRE)
    world.objects["wall"] = PlacedObject("wall", body, None)
    return world


def test_kinematic_motion_follows_the_planned_path_around_an_obstacle_on_the_straight_line():
    world = world_with_wall()
    try:
        straight = JointPath([0.0, 2.0], [rd.HOME, GOAL])
        assert world.move_kinematic(straight) == "wall"  # the check sees the obstacle on the straight line
        stopped = np.array(world.arm_positions())
        assert 0.05 < np.linalg.norm(stopped - rd.HOME) < np.linalg.norm(np.subtract(GOAL, rd.HOME)) - 0.05
        assert world.time < 2.0

        [plan] = run_probe([{"start_names": list(rd.ARM_JOINTS), "start_positions": list(rd.HOME),
                             "goal_joints": GOAL, "obstacles": [["wall", list(WALL_CENTRE), list(WALL_HALF)]],
                             "time_budget": 5.0, "seed": 3}])
        assert plan["code"] == OK, plan["message"]
        world.reset_robot()
        t0 = world.time
        path = JointPath(plan["times"], plan["positions"])
        assert world.move_kinematic(path) == ""
        assert np.allclose(world.arm_positions(), GOAL, atol=1e-6)
        assert world.time - t0 == path.duration  # the clock advances by the motion's duration
        # and the planned path really avoids the box: densely checked against the sim's own bodies
        for a, b in zip(path.positions[:-1], path.positions[1:]):
            for s in np.linspace(0, 1, 25):
                world.set_arm(a + s * (b - a))
                assert not world.pb.getClosestPoints(world.robot, world.objects["wall"].body, 0.0)
    finally:
        world.close()


def test_a_seeded_plan_is_the_same_whatever_was_planned_before():
    around = {"start_names": list(rd.ARM_JOINTS), "start_positions": list(rd.HOME), "goal_joints": GOAL,
              "obstacles": [["wall", list(WALL_CENTRE), list(WALL_HALF)]], "time_budget": 5.0}
    rng = np.random.default_rng(11)
    others = [grasp_request(rng) for _ in range(3)]
    results = run_probe([dict(around, seed=3), *others, dict(around, seed=3), dict(around, seed=4),
                         *[dict(o, seed=5 + k) for k, o in enumerate(others)], dict(around, seed=3)])
    first, again, other_seed, last = results[0], results[4], results[5], results[-1]
    assert first["code"] == OK, first["message"]
    for result in (again, last):
        assert result["positions"] == first["positions"] and result["goal"] == first["goal"]
    assert other_seed["code"] == OK and other_seed["positions"] != first["positions"]  # the seed decides
