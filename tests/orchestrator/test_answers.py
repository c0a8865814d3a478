"""What the interfaces answer, in the trial's terms (cassl.orchestrator.answers), shared by the graph's clients and
the in-process robot: the policy's answer back as the decision it encodes, the planner's codes as outcomes, how
a motion ended, the hand's status, the scene judge."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Pose

from cassl.orchestrator import answers
from cassl.orchestrator.failures import TrialFailed
from cassl.policy.service_core import Answer, response_of
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import PlanArm
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status


def test_a_policy_answer_comes_back_as_the_decision_it_encodes():
    answer = Answer(np.array([3, 1, 9, 4, 2, 0]), np.array([-2.5, 0.01, -0.4, 0.9, 2.0, 15.0]),
                    np.array([1, 2, 3, 1, 2, 3], np.uint8), (101, 77), np.array([0.25, 0.5], np.float32), "m@stage1:ab")
    decision = answers.decision_of(response_of(answer))
    assert decision.patch == (101, 77) and decision.model_id == "m@stage1:ab"
    assert decision.choice.bins.tolist() == [3, 1, 9, 4, 2, 0] and decision.choice.rules.tolist() == [1, 2, 3, 1, 2, 3]
    assert np.array_equal(decision.choice.values, answer.values) and decision.probabilities == (0.25, 0.5)


@pytest.mark.parametrize("code, outcome", [(PlanArm.Request.RESULT_UNREACHABLE, GraspTrial.OUTCOME_UNREACHABLE),
                                           (PlanArm.Request.RESULT_GOAL_IN_COLLISION, GraspTrial.OUTCOME_COLLISION),
                                           (PlanArm.Request.RESULT_NO_PLAN, GraspTrial.OUTCOME_PLAN_FAILED),
                                           (PlanArm.Request.RESULT_INVALID_REQUEST, GraspTrial.OUTCOME_ERROR)])
def test_a_plan_that_failed_is_a_failed_trial_with_the_planners_reason(code, outcome):
    with pytest.raises(TrialFailed) as failed:
        answers.planned(PlanArm.Response(result=code, message="why"))
    assert failed.value.outcome == outcome and failed.value.detail == "planning the pre-grasp: why"


def test_how_a_motion_ended_decides_the_outcome():
    answers.check_motion(answers.ARM_OK, "done", "on approach", may_stop=False)
    answers.check_motion(answers.ARM_OFF_GOAL, "off", "while lifting", may_stop=True)
    for code, may_stop, outcome in ((answers.ARM_COLLISION, True, GraspTrial.OUTCOME_COLLISION),
                                    (answers.ARM_OFF_GOAL, False, GraspTrial.OUTCOME_ERROR),
                                    (answers.ARM_ERROR, True, GraspTrial.OUTCOME_ERROR)):
        with pytest.raises(TrialFailed) as failed:
            answers.check_motion(code, "arm hit something", "on approach", may_stop)
        assert failed.value.outcome == outcome


def test_fingers_on_something_and_the_scene_judge():
    status = Status()
    status.finger_b_object_detection.status = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING
    status.finger_c_object_detection.status = ObjectDetectionStatus.OBJECT_DETECTED_OPENING
    assert answers.fingers_closing_on_something(status) == 1
    placed, lifted = Pose(), Pose()
    placed.position.z, lifted.position.z = 0.72, 0.79
    assert answers.risen(placed, [lifted]) == (True, "object lost during lift (rose 7.0 cm)")
    assert answers.risen(placed, [])[0] is False  # nothing left in the scene: it did not rise
