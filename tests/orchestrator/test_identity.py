"""A run folder's identity (RUN_DIR/run.json, cassl.orchestrator.identity), no graph: a folder moved and resumed
re-runs nothing and records under its own session, a folder of another run is refused in one line before
anything launches, and a folder made before the file adopts its bags' session."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from cassl.bag.trials import write_trials
from cassl.cli import main
from cassl.experiment.profile import load_profile
from cassl.orchestrator.bags import done_by_session
from cassl.orchestrator.identity import RUN_FILE, STUDY_SESSIONS, read_identity
from cassl.orchestrator.tasks import Task
from cassl_base.errors import ConfigError
from cassl_learner.datasets import record_from_message

SAMPLE = Path(__file__).resolve().parents[2] / "bags" / "tiny_run"  # kept without run.json, as older folders are


class Killed(Exception):
    pass


class BaggedPool:
    """A RobotPool stand-in: each trial becomes a GraspTrial of the current session, written to a bag by
    `record(bag)` as the recorder would; after `kill_after` trials it stops as a kill does."""

    def __init__(self, kill_after: int | None = None) -> None:
        self.kill_after, self.session, self.ran, self.messages = kill_after, "", [], []

    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        pass

    def run_trials(self, trials, sampling):
        from cassl_base.image_conversion import to_image_msg
        from cassl_msgs.msg import GraspControls, GraspTrial

        for trial in trials:
            if len(self.ran) == self.kill_after:
                raise Killed
            self.ran.append(trial.trial_id)
            msg = GraspTrial(session=self.session, trial_id=trial.trial_id, phase=trial.phase, stage=trial.stage,
                             design_row=trial.design_row, object_id=trial.object_id, seed=trial.seed,
                             success=trial.trial_id % 3 == 0)
            msg.object_crop = to_image_msg(np.full((8, 8, 3), 120, dtype=np.uint8), "rgb8")
            for roi in (msg.crop_roi, msg.detection.bbox):
                roi.x_offset, roi.y_offset, roi.width, roi.height = 10, 10, 8, 8
            msg.controls = GraspControls(theta=0.0, alpha=0.0, beta=0.0, height=0.5, mode=1, force=30.0,
                                         bins=[GraspControls.BIN_NONE] * 6)
            self.messages.append(msg)
            yield record_from_message(msg)

    def record(self, bag: Path) -> None:
        write_trials(bag, self.messages)


def _collect(run_dir: Path, profile: str = "tiny", **kwargs) -> Task:
    return Task("collect", load_profile(profile), run_dir, run_dir / "bags", **kwargs)


def test_a_moved_folder_resumes_under_its_session_and_runs_nothing_twice(tmp_path):
    first = tmp_path / "first"
    task = _collect(first)
    assert task.claim().session == "first" and read_identity(first).task == "collect"
    pool = BaggedPool(kill_after=20)
    with pytest.raises(Killed):
        task.run(pool, lambda line: None)
    pool.record(first / "bags" / "run")
    planned = [t.trial_id for t in task.plan()]

    moved = tmp_path / "disk2" / "renamed"  # the natural answer to a full disk
    moved.parent.mkdir()
    shutil.move(first, moved)
    resumed, lines, pool2 = _collect(moved), [], BaggedPool()
    assert resumed.claim().session == "first"  # from run.json, not the path
    resumed.run(pool2, lines.append)
    pool2.record(moved / "bags" / "run_1")
    assert "session first: 56 planned trials, 20 already in the bags" in lines[0]
    assert pool2.ran == planned[20:] and pool2.session == "first"
    sessions = done_by_session(moved / "bags")
    assert list(sessions) == ["first"] and sorted(sessions["first"]) == planned


def test_another_runs_folder_is_refused_in_one_line(tmp_path):
    _collect(tmp_path / "run").claim()
    for other, kind in (("smoke", "collect"), ("tiny", "experiment")):
        with pytest.raises(ConfigError) as refused:
            Task(kind, load_profile(other), tmp_path / "run", tmp_path / "run" / "bags").claim()
        message = str(refused.value)
        assert "\n" not in message and "holds another run" in message
        assert "profile tiny, task collect" in message and f"not this one (profile {other}, task {kind}" in message
    assert read_identity(tmp_path / "run").profile == "tiny"  # left as it was


def test_the_command_refuses_another_runs_folder_before_launching(tmp_path, monkeypatch, capsys):
    import cassl.launch.experiment as experiment

    def launch(*args, **kwargs):
        raise AssertionError("launched the graph")

    monkeypatch.setattr(experiment, "_launch", launch)
    _collect(tmp_path / "run").claim()
    assert main(["run", "--profile", "tiny", "--run-dir", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {tmp_path / 'run'} holds another run")
    _collect(tmp_path / "study").claim()
    assert main(["study", "--profile", "smoke", "--methods", "cassl", "--run-dir", str(tmp_path / "study")]) == 2
    assert not (tmp_path / "study" / "study.json").exists()  # refused before the study's command was written


def test_a_folder_of_before_the_file_adopts_its_bags_session(tmp_path):
    old = tmp_path / "tiny_run_moved"
    shutil.copytree(SAMPLE, old)
    assert not (old / RUN_FILE).exists()
    task, lines, pool = _collect(old), [], BaggedPool()
    task.run(pool, lines.append)  # claims, adopting the one session the bags hold
    assert pool.ran == [] and "session tiny_run: 56 planned trials, 112 already in the bags" in lines[0]
    assert json.loads((old / RUN_FILE).read_text())["session"] == "tiny_run"
    # no records, or several sessions: the folder's name
    (tmp_path / "empty").mkdir()
    assert _collect(tmp_path / "empty").claim().session == "empty"


def test_a_study_with_more_seeds_or_methods_is_the_same_study_and_a_plan_may_only_grow(tmp_path):
    smoke = load_profile("smoke")
    study = Task("study", smoke, tmp_path / "s", tmp_path / "s" / "bags", study_methods=("cassl",), study_seeds=(0,))
    identity = study.claim()
    assert identity.session == STUDY_SESSIONS
    more = Task("study", smoke, tmp_path / "s", tmp_path / "s" / "bags", study_methods=("cassl", "staged"),
                study_seeds=(0, 1, 2))
    assert more.claim() == identity
    with pytest.raises(ConfigError, match="holds another run"):
        Task("study", dataclasses.replace(smoke, stage_trials=smoke.stage_trials + 1), tmp_path / "s",
             tmp_path / "s" / "bags", study_methods=("cassl",)).claim()

    # a collected batch collected again with a larger one (docs/results/ablation): the same trials, grown
    small = _collect(tmp_path / "c")
    small.claim()
    tiny = load_profile("tiny")
    larger = Task("collect", dataclasses.replace(tiny, name="tiny_larger", sobol_n=2 * tiny.sobol_n), tmp_path / "c",
                  tmp_path / "c" / "bags")
    grown = larger.claim()
    assert larger.grown_from.profile == "tiny" and (grown.profile, grown.trials) == ("tiny_larger", 112)
    assert [t.trial_id for t in larger.plan()[:56]] == [t.trial_id for t in small.plan()]
    with pytest.raises(ConfigError, match="holds another run"):  # and not shrink back
        _collect(tmp_path / "c").claim()


def test_the_orchestrator_node_records_under_the_session_of_the_file(tmp_path, ros_env):
    import rclpy
    from rclpy.parameter import Parameter

    from cassl.orchestrator.node import OrchestratorNode

    _collect(tmp_path / "began_here").claim()
    moved = tmp_path / "lies_here"
    (tmp_path / "began_here").rename(moved)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env["ROS_DOMAIN_ID"]))
    try:
        node = OrchestratorNode(context=context, parameter_overrides=[
            Parameter("run_dir", value=str(moved)), Parameter("profile", value="tiny"),
            Parameter("task", value="collect"), Parameter("startup_timeout", value=0.1)])
        try:
            assert node.task.session == "began_here" and [r.session for r in node.robots] == ["began_here"]
            node.worker.join(10)  # the graph is not up: it gives up
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
