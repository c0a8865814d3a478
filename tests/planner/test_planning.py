"""Planner core through a child process: trajectories are collision-free (checked densely, at margin 0),
within limits and end at the goal; a goal inside the table (after every IK restart), bad requests, spent
collision checks and a spent time guard fail explicitly; a seeded search ends the same way however much wall time
each of its solve calls gets (what a loaded machine changes)."""

import math
import re

import numpy as np
import pytest
from probe_client import grasp_request, run_probe

from cassl_base import description as rd
from cassl_base.transforms import quaternion_matrix
from cassl_planner.chain import tcp_chain
from cassl_planner.collision import Box, CollisionWorld
from cassl_planner.ik import rotation_error
from cassl_planner.requests import GOAL_IN_COLLISION, INVALID_REQUEST, NO_PLAN, OK, UNREACHABLE, PlannerConfig

DENSE_STEP = 0.004  # rad (max-norm) between checks: five times finer than the planner's 0.02 rad (L2)
HOME = list(rd.HOME)
ABOVE_TABLE = [-0.153, -0.86, 0.282, 1.572, -0.236, 0.892, 0.213]  # free: the hand above the table, pointing down


def dense_free(world: CollisionWorld, positions: np.ndarray) -> bool:
    return all(world.segment_free(a, b, DENSE_STEP, margin=0.0) for a, b in zip(positions[:-1], positions[1:]))


def check_trajectory(world: CollisionWorld, request: dict, result: dict) -> None:
    times, q, qd = (np.array(result[k]) for k in ("times", "positions", "velocities"))
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    assert q.shape[1] == 7 and np.allclose(q[0], request["start_positions"])
    assert np.all(q >= np.array(rd.ARM_LOWER) - 1e-9) and np.all(q <= np.array(rd.ARM_UPPER) + 1e-9)
    vmax = np.array(rd.ARM_VELOCITY)
    assert np.all(np.abs(qd) <= vmax + 1e-9)
    assert np.all(np.abs(np.diff(q, axis=0)) / np.diff(times)[:, None] <= vmax + 1e-9)
    assert np.allclose(qd[-1], 0.0)
    boxes = [Box(n, tuple(c), tuple(h)) for n, c, h in request.get("obstacles", [])]
    world.set_obstacles(boxes, set(request.get("allowed_contacts", [])))
    assert dense_free(world, q), "trajectory touches something between the planner's checks"
    if "goal_position" in request:
        pos, rot = tcp_chain().pose(q[-1])
        assert np.linalg.norm(pos - request["goal_position"]) < 2e-3
        assert np.linalg.norm(rotation_error(rot, quaternion_matrix(request["goal_quaternion"]))) < 0.02


@pytest.fixture(scope="module")
def world():
    w = CollisionWorld(margin=0.0)
    yield w
    w.close()


@pytest.mark.parametrize("planner", ["EST", "RRTConnect"])
def test_grasp_trajectories_are_collision_free_and_within_limits(planner, world):
    rng = np.random.default_rng(11)
    requests = [grasp_request(rng) for _ in range(10)]
    requests[0]["planner"] = planner
    results = run_probe(requests)
    ok = [(req, res) for req, res in zip(requests, results) if res["code"] == OK]
    assert len(ok) >= 5, [r["message"] for r in results]
    for req, res in zip(requests, results):
        assert res["code"] in (OK, UNREACHABLE, GOAL_IN_COLLISION), res["message"]
        if res["code"] == OK:  # a count bounds the search, and IK (its restarts)
            assert int(re.search(r"\(([0-9]+) collision checks\)", res["message"])[1]) <= PlannerConfig().max_checks
        elif res["code"] == UNREACHABLE:
            assert f"{PlannerConfig().ik_restarts} IK seeds," in res["message"], res["message"]
    for req, res in ok:
        check_trajectory(world, req, res)


def _blocked_request(**bounds) -> dict:
    """HOME to a joint goal with a box where the straight joint-space line would take the hand (seeded)."""
    goal = ABOVE_TABLE
    middle = (np.array(HOME) + goal) / 2
    centre = tcp_chain().pose(middle)[0]
    return {"start_names": list(rd.ARM_JOINTS), "start_positions": HOME, "goal_joints": goal, "seed": 7,
            "obstacles": [["wall", centre.tolist(), [0.08, 0.08, 0.08]]], **bounds}


def test_detour_around_an_obstacle_and_no_plan_within_few_checks_or_a_tiny_guard(world):
    requests = [_blocked_request(), _blocked_request(max_checks=20), _blocked_request(time_budget=1e-4)]
    detour, counted, rushed = run_probe(requests)
    assert detour["code"] == OK, detour["message"]
    assert len(detour["times"]) > 2
    check_trajectory(world, requests[0], detour)
    assert counted["code"] == NO_PLAN and "found no path within 20 collision checks" in counted["message"]
    assert rushed["code"] == NO_PLAN and re.search(r"within 0.000 s \(after \d+ of its 20000 collision checks\)",
                                                   rushed["message"]), rushed["message"]


def test_a_seeded_search_ends_the_same_way_whatever_wall_time_its_solve_calls_get():
    """Solve calls of 0.2 ms (a starved process) or 50 ms: the same detour, or the same failure after the same
    number of checks."""
    requests = [_blocked_request(), _blocked_request(max_checks=300), grasp_request(np.random.default_rng(3))]
    requests[2]["seed"] = 5
    sliced, whole = run_probe(requests, solve_slice=2e-4), run_probe(requests, solve_slice=0.05)
    for a, b in zip(sliced, whole):
        assert a["code"] == b["code"] and a["positions"] == b["positions"], (a["message"], b["message"])
        assert re.sub(r"[0-9.]+ s", "", a["message"]) == re.sub(r"[0-9.]+ s", "", b["message"])
    assert sliced[0]["code"] == OK and sliced[1]["code"] == NO_PLAN, (sliced[0]["message"], sliced[1]["message"])


def test_goal_inside_the_table_is_refused_after_every_ik_restart():
    down = [0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)]  # tool x (approach) pointing down
    requests = [{"start_names": list(rd.ARM_JOINTS), "start_positions": HOME, "goal_position": [0.8, 0.0, z],
                 "goal_quaternion": down, "time_budget": 1.0} for z in (0.675, 0.60)]
    for res in run_probe(requests):
        assert res["code"] in (UNREACHABLE, GOAL_IN_COLLISION), res["message"]
        assert f"{PlannerConfig().ik_restarts} IK seeds," in res["message"], res["message"]


def test_bad_requests_are_rejected_and_the_core_keeps_serving():
    names = list(rd.ARM_JOINTS)
    good = {"start_names": names, "start_positions": HOME, "goal_joints": ABOVE_TABLE,
            "time_budget": 2.0}
    bad = [
        ({**good, "start_positions": [math.nan] + HOME[1:]}, "non-finite"),
        ({**good, "start_names": names[:6], "start_positions": HOME[:6]}, "lacks arm joints"),
        ({**good, "start_positions": HOME[:6]}, "names but"),
        ({**good, "goal_joints": [0.0] * 6}, "expected 7"),
        ({**good, "goal_joints": [0.0, math.nan, 0, 0, 0, 0, 0]}, "non-finite"),
        ({**good, "goal_joints": [5.0, 0, 0, 0, 0, 0, 0]}, "beyond its limits"),
        ({**good, "goal_joints": [], "goal_position": [0.6, 0.0, 0.9], "goal_quaternion": [0, 0, 0, 2.0]},
         "unit quaternion"),
        ({**good, "time_budget": math.nan}, "time_budget"),
    ]
    results = run_probe([b for b, _ in bad] + [good])
    for (_, text), res in zip(bad, results):
        assert res["code"] == INVALID_REQUEST and text in res["message"], res["message"]
    assert results[-1]["code"] == OK, results[-1]["message"]


def test_hand_may_touch_the_table_only_when_allowed():
    down = [0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)]
    base = {"start_names": list(rd.ARM_JOINTS), "start_positions": HOME, "goal_position": [0.62, 0.0, 0.705],
            "goal_quaternion": down, "obstacles": [["0", [0.62, 0.0, 0.74], [0.03, 0.02, 0.04]]], "time_budget": 2.0}
    refused, allowed = run_probe([{**base, "allowed_contacts": ["0"]}, {**base, "allowed_contacts": ["0", "table"]}])
    assert refused["code"] == GOAL_IN_COLLISION and "table" in refused["message"], refused["message"]
    assert allowed["code"] == OK, allowed["message"]
