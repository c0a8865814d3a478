"""The grasp trial as a function (cassl.orchestrator.trial) on a fake robot: no ROS, no graph, milliseconds
a trial. The sequence of verbs, every outcome (success, miss, slip, collision, unreachable, plan failure,
no detection, timeout, a placement answer for another object, a refused goal, an exception), how far a
failed trial's record came, and the GraspTrial built from a result."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Pose
from sensor_msgs.msg import Image

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator import records
from cassl.orchestrator.failures import NodeTimeout, TrialFailed
from cassl.orchestrator.trial import Decision, Moved, Seen, plan_seed, run_grasp_trial
from cassl_base import description as rd
from cassl_base.camera import Intrinsics
from cassl_base.motion import LIFT_HEIGHT, TABLE_BACKOFF
from cassl_base.transforms import quaternion_matrix
from cassl_base.workcell import canonical_yaw
from cassl_learner import samplers
from cassl_msgs.msg import DetectedObject, DetectedObjects, GraspTrial
from cassl_planner import cartesian
from cassl_planner.ik import ArmIK
from cassl_planner.joint_trajectory import Trajectory

TRIAL = PlannedTrial(7, 0, 0, 3, "rand_010", 12345)
VALUES = np.array([0.3, 0.05, -0.1, 0.5, 2.0, 40.0])  # theta alpha beta height mode force
DESIGN = Sampling("quasi_random", values=VALUES)
OUT = GraspTrial  # the outcome codes
IK = ArmIK()


def _detections(*areas: int) -> DetectedObjects:
    objects = []
    for i, area in enumerate(areas):
        obj = DetectedObject(id=i, mask_area=area, height_pc=0.75, table_height=0.70)
        obj.bbox.x_offset, obj.bbox.y_offset, obj.bbox.width, obj.bbox.height = 300 + 50 * i, 220, 40, 30
        objects.append(obj)
    return DetectedObjects(objects=objects)


class FakeRobot:
    """A robot that does each verb well; `fail[verb]` makes that verb raise, other fields change answers."""

    def __init__(self) -> None:
        self.ik = IK
        self.calls: list[tuple] = []
        self.fail: dict[str, Exception] = {}
        self.touched: tuple[str, ...] = ()
        self.on_something, self.is_held = True, True
        self.placed_pose: Pose | None = records.yaw_pose(0.63, 0.0, 0.4)
        self.rgb = Image(width=640, height=480, encoding="rgb8", step=640 * 3, data=bytes(640 * 480 * 3))
        self.ends: list[np.ndarray] = []  # where each motion left the arm

    def _called(self, verb: str, *args) -> None:
        self.calls.append((verb, *args))
        if verb in self.fail:
            raise self.fail[verb]

    def reset(self) -> float:
        self._called("reset")
        return 10.0

    def place(self, object_id, seed, pose):
        self._called("place", object_id, seed, pose)
        return self.placed_pose, 10.5

    def perceive(self, after):
        self._called("perceive", after)
        return Seen(_detections(900, 400), self.rgb, np.ones((480, 640), np.float32))

    def choose(self, trial, sampling, seen):
        self._called("choose", sampling.mode)
        return Decision(samplers.fixed(VALUES), (321, 236), "m", (0.5,) * 68)

    def camera(self):
        return Intrinsics(), *rd.camera_pose()

    def plan(self, after, position, quaternion, seen, seed):
        self._called("plan", after, seed)
        q = IK.solve(np.asarray(position), quaternion_matrix(quaternion), np.random.default_rng(0)).q
        assert q is not None, "the grasp must be reachable"
        return Trajectory(np.array([0.0, 1.0]), np.array([rd.HOME, q]))

    def set_mode(self, mode):
        self._called("set_mode", mode)

    def move(self, trajectory, what, guarded=False, may_stop=False, open_hand=False):
        self._called("move", what, guarded, may_stop, open_hand)
        self.ends.append(np.asarray(trajectory.positions[-1]))
        return Moved(self.ends[-1], self.touched if guarded else ())

    def close(self, effort):
        self._called("close", effort)
        return self.on_something

    def arm_after_close(self):
        self._called("arm_after_close")
        return self.ends[-1]  # where the approach (or the back-off) left the arm

    def held(self, placed, seen):
        self._called("held", placed)
        return self.is_held, "object lost during lift (rose 1.0 cm)"

    @property
    def verbs(self) -> list[str]:
        return [c[0] for c in self.calls]


@pytest.fixture
def robot():
    return FakeRobot()


def test_a_trial_that_goes_well_runs_every_step_in_order(robot):
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert result.success and result.detail == "", result.detail
    assert robot.verbs == ["reset", "place", "perceive", "choose", "plan", "set_mode", "move", "move", "close",
                           "arm_after_close", "move", "held"]
    moves = [c[1:] for c in robot.calls if c[0] == "move"]
    assert moves == [("to the pre-grasp", False, False, True), ("on approach", True, True, False),
                     ("while lifting", False, True, False)]  # the hand opens on the way to the pre-grasp
    assert ("plan", 10.0, plan_seed(TRIAL)) in robot.calls  # from the arm after the reset, seeded by the trial
    assert ("set_mode", 2) in robot.calls
    assert result.decision.model_id == "m" and result.seen.target.mask_area == 900  # the largest detection
    assert result.object_pose is robot.placed_pose
    assert set(result.times) == {"perception", "policy", "planning", "execution"} and result.total_time > 0


def test_the_lift_rises_lift_height_from_where_the_arm_stood_after_the_close(robot):
    lifts = []
    move = robot.move

    def spy(trajectory, what, **kwargs):
        if what == "while lifting":
            lifts.append(trajectory)
        return move(trajectory, what, **kwargs)

    robot.move = spy
    assert run_grasp_trial(robot, TRIAL, Sampling("greedy")).success
    (lift,) = lifts
    start, top = (IK.chain.pose(q)[0] for q in (lift.positions[0], lift.positions[-1]))
    assert top - start == pytest.approx([0.0, 0.0, LIFT_HEIGHT], abs=2e-3)
    assert np.all(np.diff(lift.times) > 0)


def test_an_approach_stopped_on_the_table_backs_off_before_closing(robot):
    robot.touched = ("table",)
    assert run_grasp_trial(robot, TRIAL, Sampling("greedy")).success
    moves = [c[1] for c in robot.calls if c[0] == "move"]
    assert moves == ["to the pre-grasp", "on approach", "backing off the table", "while lifting"]
    approach_end, back = robot.ends[1], robot.ends[2]
    assert np.linalg.norm(IK.chain.pose(back)[0] - IK.chain.pose(approach_end)[0]) == pytest.approx(TABLE_BACKOFF,
                                                                                                      abs=1e-3)


def test_a_design_row_is_tried_at_a_patch_drawn_in_the_box_from_the_trials_seed(robot):
    first = run_grasp_trial(robot, TRIAL, DESIGN)
    again = run_grasp_trial(robot, TRIAL, DESIGN)
    assert "choose" not in robot.verbs  # no policy asked
    x, y = first.decision.patch
    assert (x, y) == again.decision.patch and 300 <= x < 340 and 220 <= y < 250
    assert np.allclose(first.decision.choice.values, VALUES)


def test_a_canonical_placement_asks_for_its_pose_and_a_random_one_for_none(robot):
    run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    run_grasp_trial(robot, PlannedTrial(8, 3, 0, -1, "rand_010", 5, placement="E"), Sampling("greedy"))
    (_, _, _, random_pose), (_, _, _, east) = [c for c in robot.calls if c[0] == "place"]
    assert random_pose is None and east == records.yaw_pose(*records.PLACE_CENTRE, canonical_yaw("E"))
    robot.placed_pose = None  # a person placed it: the trial keeps the pose it asked for
    result = run_grasp_trial(robot, PlannedTrial(9, 3, 0, -1, "rand_010", 5, placement="E"), Sampling("greedy"))
    assert result.object_pose == east


@pytest.mark.parametrize("verb, outcome", [
    ("reset", OUT.OUTCOME_ERROR), ("place", OUT.OUTCOME_ERROR), ("perceive", OUT.OUTCOME_NO_DETECTION),
    ("choose", OUT.OUTCOME_ERROR), ("plan", OUT.OUTCOME_PLAN_FAILED), ("plan", OUT.OUTCOME_UNREACHABLE),
    ("set_mode", OUT.OUTCOME_ERROR), ("move", OUT.OUTCOME_COLLISION), ("close", OUT.OUTCOME_ERROR),
])
def test_a_step_that_fails_ends_the_trial_with_its_outcome(robot, verb, outcome):
    robot.fail[verb] = TrialFailed(outcome, f"{verb} failed")
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert (result.success, result.outcome, result.detail) == (False, outcome, f"{verb} failed")
    assert robot.verbs[-1] == verb  # nothing after it


def test_a_miss_a_slip_an_unreachable_approach_a_timeout_and_an_exception(robot, monkeypatch):
    robot.on_something = False
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert result.outcome == OUT.OUTCOME_MISSED and robot.verbs[-1] == "close"
    robot.on_something, robot.is_held = True, False
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert (result.outcome, result.detail) == (OUT.OUTCOME_SLIPPED, "object lost during lift (rose 1.0 cm)")
    robot.is_held = True
    robot.fail["arm_after_close"] = NodeTimeout("/joint_states: none after closing")
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert (result.outcome, result.detail) == (OUT.OUTCOME_TIMEOUT, "/joint_states: none after closing")
    robot.fail = {"choose": ZeroDivisionError("division by zero")}
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert result.outcome == OUT.OUTCOME_ERROR and result.detail == "ZeroDivisionError: division by zero"
    assert "Traceback" in result.error
    robot.fail = {}
    monkeypatch.setattr(cartesian, "approach", lambda *a: None)
    result = run_grasp_trial(robot, TRIAL, Sampling("greedy"))
    assert (result.outcome, result.detail) == (OUT.OUTCOME_UNREACHABLE, "no IK solution along the approach line")
    assert robot.verbs[-1] == "plan"  # the hand is not touched before the approach exists


def test_the_record_holds_what_the_trial_came_to(robot):
    robot.fail["perceive"] = TrialFailed(OUT.OUTCOME_NO_DETECTION, "no object detected within 5 s")
    msg = records.trial_message(TRIAL, Sampling("greedy"), run_grasp_trial(robot, TRIAL, Sampling("greedy")),
                                "s", "/robot_1", 12.5)
    assert (msg.outcome, msg.success, msg.robot, msg.session) == (OUT.OUTCOME_NO_DETECTION, False, "/robot_1", "s")
    assert (msg.object_crop.width, msg.crop_roi.width) == (1, 1)  # no image yet: the blank crop
    assert list(msg.sampling_rules) == [int(r) for r in records.UNCHOSEN.rules]  # no controls chosen yet
    assert msg.object_pose.orientation.z == pytest.approx(robot.placed_pose.orientation.z)
    assert msg.header.stamp.sec == 12 and msg.header.frame_id == "base_link"
    design = records.trial_message(TRIAL, DESIGN, run_grasp_trial(robot, TRIAL, DESIGN), "s", "", 1.0)
    assert design.controls.theta == pytest.approx(VALUES[0]) and design.controls.mode == 2  # the design row's
    robot.fail = {}
    result = run_grasp_trial(robot, TRIAL, Sampling("cassl_stage", stage_dimension="theta"))
    msg = records.trial_message(TRIAL, Sampling("cassl_stage", stage_dimension="theta"), result, "s", "", 1.0)
    assert msg.success and msg.dimension == "theta" and (msg.patch_x, msg.patch_y) == (321, 236)
    assert msg.detection.mask_area == 900 and msg.object_crop.width > 40  # the crop around the target's box
    assert msg.model_id == "m" and len(msg.probabilities) == 68
    assert msg.grasp_pose.position.z > 0.7 and msg.total_time == pytest.approx(result.total_time)
