"""The policy core without DDS: every mode, the patch and probabilities it reports, and bad requests."""
import math

import numpy as np
import pytest
from policy_helpers import BOX, SCENE, make_request

from cassl.policy.service_core import PolicyCore, PolicyRequestError, stage_order
from cassl_learner import samplers
from cassl_learner.checkpoints import CheckpointError, load_checkpoint
from cassl_learner.controls import BINS, CONTROLS, NAMES
from cassl_learner.inference import infer
from cassl_msgs.srv import GetGraspPolicy

Req = GetGraspPolicy.Request


@pytest.fixture
def core(checkpoints):
    core = PolicyCore(n_patches=30)
    core.load(checkpoints[0])
    return core


def test_greedy_is_the_learner_choice_on_the_best_patch(core, checkpoints):
    answer = core.answer(make_request(Req.MODE_GREEDY, seed=11))
    model = load_checkpoint(checkpoints[0]).model
    result = infer(model, SCENE, BOX, np.random.default_rng(11), n_patches=30)
    assert answer.patch == result.centre
    assert np.array_equal(answer.bins, result.greedy().bins)
    assert np.allclose(answer.values, result.greedy().values)
    assert np.all(answer.rules == samplers.Rule.GREEDY)
    assert answer.probabilities.dtype == np.float32 and answer.probabilities.shape == (sum(BINS),)
    assert np.allclose(answer.probabilities, np.concatenate(result.patch_probs), atol=1e-6)
    x, y, w, h = BOX
    assert x <= answer.patch[0] < x + w and y <= answer.patch[1] < y + h
    assert answer.model_id.startswith("stage0.pt@stage0:") and answer.model_id == core.model_id


def test_answers_are_seeded(core):
    for mode in (Req.MODE_GREEDY, Req.MODE_EPSILON_GREEDY, Req.MODE_RANDOM):
        a, b = (core.answer(make_request(mode, seed=5, epsilon=0.5)) for _ in range(2))
        assert a.patch == b.patch and np.array_equal(a.bins, b.bins) and np.array_equal(a.rules, b.rules)
    draws = {tuple(core.answer(make_request(Req.MODE_RANDOM, seed=s)).bins) for s in range(10)}
    assert len(draws) > 5


def test_epsilon_greedy_rules(core):
    assert np.all(core.answer(make_request(Req.MODE_EPSILON_GREEDY, epsilon=0.0)).rules == samplers.Rule.GREEDY)
    answer = core.answer(make_request(Req.MODE_EPSILON_GREEDY, epsilon=1.0))
    assert np.all(answer.rules == samplers.Rule.EPSILON_RANDOM)


def test_cassl_stage_rules(core):
    answer = core.answer(make_request(Req.MODE_CASSL_STAGE, stage_dimension="beta",
                                      learned_dimensions=["height", "theta"], seed=2))
    assert answer.rules[NAMES.index("beta")] == samplers.Rule.UNCERTAINTY
    others = [r for i, r in enumerate(answer.rules) if NAMES[i] != "beta"]
    assert set(others) <= {samplers.Rule.GREEDY, samplers.Rule.EPSILON_RANDOM}
    p_beta = answer.probabilities[sum(BINS[:2]):sum(BINS[:3])]
    assert answer.bins[2] == samplers.uncertainty_bin(p_beta)
    assert stage_order("beta", ["height", "theta"]) == (("height", "theta", "beta", "alpha", "mode", "force"), 3)


def test_random_needs_no_model():
    answer = PolicyCore().answer(make_request(Req.MODE_RANDOM, seed=1))
    assert np.all(answer.rules == samplers.Rule.RANDOM) and answer.model_id == "" and answer.probabilities.size == 0
    for c, b, v in zip(CONTROLS, answer.bins, answer.values):
        assert v == c.bin_value(int(b))
    x, y, w, h = BOX
    assert x <= answer.patch[0] < x + w and y <= answer.patch[1] < y + h


@pytest.mark.parametrize("request_, reason", [
    (make_request(image=np.zeros((0, 0, 3), np.uint8)), "bad image: empty image"),
    (make_request(encoding="bgr8"), "bad image: expected a rgb8 image, got 'bgr8'"),
    (make_request(box=(60, 40, 0, 10)), "bounding box (60, 40, 0, 10) (x, y, w, h) is empty"),
    (make_request(box=(150, 40, 20, 20)), "bounding box (150, 40, 20, 20) (x, y, w, h) is outside the 160x120 image"),
    (make_request(mode=7), "unknown mode 7; modes are 0 (greedy), 1 (epsilon_greedy), 2 (cassl_stage), 3 (random)"),
    (make_request(Req.MODE_CASSL_STAGE, stage_dimension="gamma"), "cassl_stage: unknown control 'gamma'"),
    (make_request(Req.MODE_CASSL_STAGE, stage_dimension="mode", learned_dimensions=["mode"]), "repeat a control"),
    (make_request(Req.MODE_EPSILON_GREEDY, epsilon=math.nan), "epsilon must be a number in [0, 1], got nan"),
    (make_request(Req.MODE_EPSILON_GREEDY, epsilon=1.5), "epsilon must be a number in [0, 1], got 1.5"),
])
def test_bad_requests_are_refused_and_the_core_keeps_working(core, request_, reason):
    with pytest.raises(PolicyRequestError) as err:
        core.answer(request_)
    assert reason in str(err.value)
    assert core.answer(make_request()).model_id == core.model_id


def test_model_modes_without_a_model_say_so():
    with pytest.raises(PolicyRequestError, match="needs a model and none is loaded"):
        PolicyCore().answer(make_request(Req.MODE_GREEDY))


def test_switching_models_and_a_failed_load_keeps_the_old(core, checkpoints, tmp_path):
    first = core.model_id
    second = core.load(checkpoints[1])
    assert second.startswith("stage1.pt@stage1:") and second != first
    assert core.answer(make_request()).model_id == second
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    for bad in (tmp_path / "missing.pt", tmp_path / "junk.pt"):
        with pytest.raises(CheckpointError):
            core.load(bad)
        assert core.model_id == second


def test_bad_configuration():
    for kwargs in ({"n_patches": 0}, {"patch_scale": 0.0}, {"epsilon_pre": 1.2}):
        with pytest.raises(ValueError):
            PolicyCore(**kwargs)
