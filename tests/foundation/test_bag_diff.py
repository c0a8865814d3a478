"""`cassl bag diff`: two runs' trials compared field by field, durations, stamp, session and robot aside."""

from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("rclpy")

from cassl.bag.diff import diff_trials  # noqa: E402
from cassl.bag.trials import write_trials  # noqa: E402
from cassl_msgs.msg import GraspTrial  # noqa: E402


def _trials(session: str, robot: str, changes: dict | None = None) -> list[GraspTrial]:
    out = []
    for k in range(3):
        msg = GraspTrial(session=session, robot=robot, trial_id=k, object_id="rand_010", seed=k,
                         total_time=1.0 + k + len(session), planning_time=0.1 * len(session),
                         failure_detail=f"no IK solution (30 IK seeds, {0.01 * len(session):.3f} s)")
        msg.controls.bins = [k, 0, 0, 0, 0, 0]
        msg.object_pose.position.x = 0.6
        for key, value in (changes or {}).get(k, {}).items():
            setattr(msg, key, value)
        out.append(msg)
    return out


def test_runs_that_differ_only_in_durations_session_and_robot_agree(tmp_path):
    """Durations quoted in a failure's text included."""
    write_trials(tmp_path / "a", _trials("first", "/robot_0"))
    write_trials(tmp_path / "b", _trials("second-session", "/robot_1"))
    assert diff_trials([tmp_path / "a"], [tmp_path / "b"]) == []


def test_a_changed_outcome_a_nested_field_and_a_missing_trial_are_named(tmp_path):
    write_trials(tmp_path / "a", _trials("s", ""))
    changed = _trials("s", "", {1: {"outcome": GraspTrial.OUTCOME_MISSED, "failure_detail": "no finger"}})
    changed[2].object_pose.position.x = 0.61
    write_trials(tmp_path / "b", changed + [GraspTrial(trial_id=9)])
    lines = diff_trials([tmp_path / "a"], [tmp_path / "b"])
    assert lines == ["trial 9: only in B",
                     "trial 1: failure_detail: 'no IK solution (30 IK seeds, _ s)' != 'no finger'",
                     "trial 1: outcome: 0 != 1", "trial 2: object_pose.position.x: 0.6 != 0.61"]


def test_the_command_exits_1_on_a_difference_and_2_on_a_bad_bag(tmp_path):
    write_trials(tmp_path / "a", _trials("s", ""))
    write_trials(tmp_path / "b", _trials("s", "", {0: {"success": True}}))
    run = lambda *a: subprocess.run([sys.executable, "-m", "cassl.cli", "bag", "diff", *map(str, a)],  # noqa: E731
                                    capture_output=True, text=True)
    same, differ, bad = run(tmp_path / "a", tmp_path / "a"), run(tmp_path / "a", tmp_path / "b"), \
        run(tmp_path / "a", tmp_path / "missing")
    assert same.returncode == 0 and "agree" in same.stdout
    assert differ.returncode == 1 and "trial 0: success: False != True" in differ.stdout
    assert bad.returncode == 2 and "no such bag" in bad.stderr and "Traceback" not in bad.stderr
