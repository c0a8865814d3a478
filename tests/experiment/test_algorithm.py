"""Algorithm 1's driver: every step's outputs, and resuming after a kill without losing or repeating a trial.

The executor here is a test double (synthetic_executor.SyntheticExecutor).
"""

import json
from dataclasses import replace

import pytest
from synthetic_executor import Killed, SyntheticExecutor

from cassl.experiment.algorithm import Algorithm1
from cassl.experiment.plan import experiment_plan
from cassl.experiment.profile import load_profile
from cassl_base.codes import Phase
from cassl_learner import samplers
from cassl_learner.checkpoints import load_checkpoint

SPLITS = {"train": [f"t{i}" for i in range(6)], "A": [f"t{i}" for i in range(3)], "B": ["b0", "b1"]}


@pytest.fixture
def profile():
    return load_profile("tiny")


def run(profile, run_dir, executor, done=None):
    plan = experiment_plan(profile, lambda: SPLITS)
    lines = []
    algorithm = Algorithm1(profile, plan, run_dir, executor, dict(done or {}), lambda *a: lines.append(a))
    return plan, algorithm, algorithm.run(), lines


def test_plan_is_fixed_by_the_profile(profile):
    plan = experiment_plan(profile, lambda: SPLITS)
    assert plan == experiment_plan(profile, lambda: SPLITS)
    assert [t.trial_id for t in plan] == list(range(len(plan)))
    sens = [t for t in plan if t.phase == Phase.SENSITIVITY]
    assert [t.design_row for t in sens] == list(range(14 * profile.sobol_n))
    assert [sum(t.phase == Phase.CURRICULUM and t.stage == k for t in plan) for k in range(1, 7)] == [6] * 6
    evaluation = [t for t in plan if t.phase == Phase.EVALUATION]
    assert {t.stage for t in evaluation} == {0, 6} and {t.object_id for t in evaluation} == {"b0", "b1"}
    assert len({t.seed for t in plan}) == len(plan)


def test_run_leaves_indices_curriculum_checkpoints_and_evaluation(profile, tmp_path):
    executor = SyntheticExecutor()
    plan, algorithm, results, lines = run(profile, tmp_path, executor)
    assert sorted(executor.calls) == list(range(len(plan)))
    indices = json.loads((tmp_path / "indices.json").read_text())
    assert indices["design_rows"] == 56 and set(indices["trials"]["S1"]) == set(samplers.NAMES)
    curriculum = json.loads((tmp_path / "curriculum.json").read_text())
    assert sorted(curriculum["order"]) == sorted(samplers.NAMES) and curriculum["steps"]
    for stage in range(7):
        checkpoint = load_checkpoint(tmp_path / "checkpoints" / f"stage_{stage}.pt")
        assert checkpoint.stage == stage and checkpoint.curriculum == tuple(curriculum["order"])
    assert set(results) == {"M0", "M6"} and results["M6"]["B"]["trials"] == 2
    assert json.loads((tmp_path / "evaluation.json").read_text()) == results
    labels = {line[0] for line in lines}
    assert "sensitivity" in labels and any(label.startswith("stage 6") for label in labels)


def test_killed_run_resumes_without_losing_or_repeating_a_trial(profile, tmp_path):
    first = SyntheticExecutor(kill_after=70)  # past the batch (56) and stage 1, inside stage 3
    plan = experiment_plan(profile, lambda: SPLITS)
    done: dict = {}
    with pytest.raises(Killed):
        Algorithm1(profile, plan, tmp_path, first, done, lambda *a: None).run()
    assert len(done) == 70
    stage1 = (tmp_path / "checkpoints" / "stage_1.pt").stat().st_mtime_ns
    second = SyntheticExecutor()
    Algorithm1(profile, plan, tmp_path, second, done, lambda *a: None).run()
    assert sorted(first.calls + second.calls) == list(range(len(plan)))  # none lost, none twice
    assert (tmp_path / "checkpoints" / "stage_1.pt").stat().st_mtime_ns == stage1  # trained once


@pytest.mark.parametrize("change", [{"epochs": 2}, {"lr": 5e-4}, {"batch_size": 16}])
def test_changed_training_settings_retrain_every_stage(profile, tmp_path, change):
    _, first, _, _ = run(profile, tmp_path, SyntheticExecutor())
    trained = {k: (tmp_path / "checkpoints" / f"stage_{k}.pt").stat().st_mtime_ns for k in range(7)}
    changed = replace(profile, train=replace(profile.train, **change))
    second = SyntheticExecutor()
    run(changed, tmp_path, second, first.done)
    assert second.calls == []  # same trials, new models
    for k in range(7):
        path = tmp_path / "checkpoints" / f"stage_{k}.pt"
        assert path.stat().st_mtime_ns != trained[k] and load_checkpoint(path).train == changed.train
