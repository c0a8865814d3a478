"""The policy server node over DDS, in its own process: every mode, model switching, bad requests."""
import math
from pathlib import Path

import numpy as np
from policy_helpers import BOX, SCENE, make_request

from cassl.policy.service_core import PolicyCore
from cassl_learner.controls import BINS, NAMES
from cassl_learner.samplers import Rule
from cassl_msgs.srv import GetGraspPolicy, LoadPolicy

Req = GetGraspPolicy.Request
PARAMS = Path(__file__).resolve().parents[2] / "config" / "policy_server.yaml"


def call(node, spin_until, client, request, timeout=20.0):
    return spin_until.call(node, client, request, timeout)  # the calls here are idempotent


def clients(node, spin_until, server):
    grasp = node.create_client(GetGraspPolicy, "/policy/get_grasp")
    load = node.create_client(LoadPolicy, "/policy/load")
    assert spin_until(node, lambda: grasp.service_is_ready() and load.service_is_ready()
                      or server.poll() is not None, 30), "no policy server"
    assert server.poll() is None, "policy server exited"
    # service_is_ready() sees the server's request reader; its response writer may match our reader
    # later, and a response sent before that is dropped ("failed to send response"): let discovery settle.
    spin_until(node, lambda: False, 1.0)
    return grasp, load


def test_every_mode_model_switch_and_bad_requests(checkpoints, start_node, ros_node, spin_until):
    server = start_node("policy_server", PARAMS,
                        parameters={"checkpoint": str(checkpoints[0]), "n_patches": 30})
    grasp, load = clients(ros_node, spin_until, server)
    local = PolicyCore(n_patches=30)
    local.load(checkpoints[0])

    greedy = call(ros_node, spin_until, grasp, make_request(Req.MODE_GREEDY, seed=4))
    expected = local.answer(make_request(Req.MODE_GREEDY, seed=4))
    assert greedy.success, greedy.message
    assert (greedy.patch_x, greedy.patch_y) == expected.patch
    assert list(greedy.controls.bins) == expected.bins.tolist() and list(greedy.sampling_rules) == [Rule.GREEDY] * 6
    assert math.isclose(greedy.controls.theta, expected.values[0]) and greedy.controls.mode == int(expected.values[4])
    assert len(greedy.probabilities) == sum(BINS)
    assert np.allclose(greedy.probabilities, expected.probabilities, atol=1e-5)
    assert greedy.model_id == local.model_id

    eps = call(ros_node, spin_until, grasp, make_request(Req.MODE_EPSILON_GREEDY, epsilon=1.0))
    assert eps.success and list(eps.sampling_rules) == [Rule.EPSILON_RANDOM] * 6
    stage = call(ros_node, spin_until, grasp, make_request(Req.MODE_CASSL_STAGE, stage_dimension="force",
                                                           learned_dimensions=["theta"]))
    assert stage.success and stage.sampling_rules[NAMES.index("force")] == Rule.UNCERTAINTY
    rand = call(ros_node, spin_until, grasp, make_request(Req.MODE_RANDOM, seed=9))
    assert rand.success and list(rand.sampling_rules) == [Rule.RANDOM] * 6 and rand.model_id == ""
    assert BOX[0] <= rand.patch_x < BOX[0] + BOX[2] and BOX[1] <= rand.patch_y < BOX[1] + BOX[3]

    bad = [make_request(image=np.zeros((0, 0, 3), np.uint8)), make_request(encoding="bgr8"),
           make_request(box=(100, 100, 80, 80)), make_request(box=(10, 10, 0, 0)), make_request(mode=9),
           make_request(Req.MODE_CASSL_STAGE, stage_dimension="wrist"),
           make_request(Req.MODE_EPSILON_GREEDY, epsilon=math.nan)]
    reasons = []
    for request in bad:
        answer = call(ros_node, spin_until, grasp, request)
        assert not answer.success and answer.message
        reasons.append(answer.message)
    assert "empty image" in reasons[0] and "expected a rgb8 image" in reasons[1] and "outside" in reasons[2]
    assert "empty" in reasons[3] and "unknown mode 9" in reasons[4] and "unknown control 'wrist'" in reasons[5]
    assert "epsilon" in reasons[6]

    failed = call(ros_node, spin_until, load, LoadPolicy.Request(checkpoint="/nonexistent/model.pt"))
    assert not failed.success and "no such checkpoint" in failed.message and failed.model_id == local.model_id
    switched = call(ros_node, spin_until, load, LoadPolicy.Request(checkpoint=str(checkpoints[1])))
    assert switched.success and switched.model_id.startswith("stage1.pt@stage1:")
    after = call(ros_node, spin_until, grasp, make_request(Req.MODE_GREEDY, seed=4))
    assert after.success and after.model_id == switched.model_id
    local.load(checkpoints[1])
    assert np.allclose(after.probabilities, local.answer(make_request(seed=4)).probabilities, atol=1e-5)
    assert server.poll() is None


def test_without_a_checkpoint_only_random_answers(checkpoints, start_node, ros_node, spin_until):
    server = start_node("policy_server", PARAMS, parameters={"n_patches": 20})
    grasp, load = clients(ros_node, spin_until, server)
    refused = call(ros_node, spin_until, grasp, make_request(Req.MODE_GREEDY))
    assert not refused.success and "none is loaded" in refused.message
    assert call(ros_node, spin_until, grasp, make_request(Req.MODE_RANDOM)).success
    assert call(ros_node, spin_until, load, LoadPolicy.Request(checkpoint=str(checkpoints[0]))).success
    answer = call(ros_node, spin_until, grasp, make_request(Req.MODE_GREEDY, image=SCENE))
    assert answer.success and answer.model_id.startswith("stage0.pt@stage0:")
    assert server.poll() is None


def test_a_bad_start_checkpoint_is_a_configuration_error(tmp_path, start_node):
    server = start_node("policy_server", parameters={"checkpoint": str(tmp_path / "none.pt")})
    assert server.wait(30) == 2
    assert "no such checkpoint" in start_node.output(server)
