"""The codes defined once in plain Python (cassl_base.codes, cassl_learner.samplers.Rule, the controls' order)
agree with the interface definitions: every constant of GraspTrial and GetGraspPolicy, and GraspControls'
fields."""

from __future__ import annotations

import numpy as np
import pytest

from cassl_base.codes import LABELLED, Outcome, Phase, PolicyMode
from cassl_learner.controls import NAMES, message_fields, values_of
from cassl_learner.samplers import Rule
from cassl_msgs.msg import GraspControls, GraspTrial
from cassl_msgs.srv import GetGraspPolicy


def _constants(cls, prefix: str) -> dict[str, int]:
    return {k[len(prefix):]: getattr(cls, k) for k in dir(cls) if k.startswith(prefix) and k.isupper()}


@pytest.mark.parametrize("enum, cls, prefix", [(Phase, GraspTrial, "PHASE_"), (Outcome, GraspTrial, "OUTCOME_"),
                                               (Rule, GraspTrial, "RULE_"),
                                               (PolicyMode, GetGraspPolicy.Request, "MODE_")])
def test_each_code_is_the_interfaces_constant(enum, cls, prefix):
    assert {m.name: m.value for m in enum} == _constants(cls, prefix)


def test_labelled_outcomes_are_those_a_grasp_decided():
    assert LABELLED == {Outcome.SUCCESS, Outcome.MISSED, Outcome.SLIPPED, Outcome.COLLISION, Outcome.UNREACHABLE}


def test_policy_mode_labels_are_the_sampling_modes():
    assert [m.label for m in PolicyMode] == ["greedy", "epsilon_greedy", "cassl_stage", "random"]


def test_the_controls_are_graspcontrols_fields_and_convert_both_ways():
    fields = [f for f in GraspControls.get_fields_and_field_types() if f != "bins"]
    assert sorted(fields) == sorted(NAMES)
    values = np.array([0.5, -0.1, 0.2, 0.7, 2.0, 33.0])
    msg = GraspControls(**message_fields(values))
    assert msg.mode == 2 and np.allclose(values_of(msg), values)
