"""Algorithm 1's driver: every step's outputs, and resuming after a kill without losing or repeating a trial.

The executor here is a test double: success depends on known bins (height high and force strong),
the crop is a coloured square, and the stage policy is played by the learner's own samplers on the
current checkpoint, as the policy server does.
"""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cassl.experiment.algorithm import Algorithm1, Sampling
from cassl.experiment.plan import CURRICULUM, EVALUATION, SENSITIVITY, PlannedTrial, experiment_plan
from cassl.experiment.profile import load_profile
from cassl_learner import samplers
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.datasets import TrialRecord
from cassl_learner.inference import infer

SPLITS = {"train": [f"t{i}" for i in range(6)], "A": [f"t{i}" for i in range(3)], "B": ["b0", "b1"]}
SIZE = 48


class Killed(Exception):
    pass


class SyntheticExecutor:
    def __init__(self, kill_after: int | None = None) -> None:
        self.calls: list[int] = []
        self.model = None
        self.kill_after = kill_after

    def use_model(self, checkpoint: Path) -> None:
        self.model = load_checkpoint(checkpoint).model

    def run_trials(self, trials, sampling):
        for trial in trials:
            yield self.run_trial(trial, sampling(trial))

    def run_trial(self, trial: PlannedTrial, sampling: Sampling) -> TrialRecord:
        if self.kill_after is not None and len(self.calls) == self.kill_after:
            raise Killed
        self.calls.append(trial.trial_id)
        rng = np.random.default_rng(trial.seed)
        crop = np.full((SIZE, SIZE, 3), 60 + 30 * int(trial.object_id[-1]), np.uint8)
        if sampling.mode == "quasi_random":
            choice = samplers.quasi_random(sampling.values)
        else:
            probs = infer(self.model, crop, (0, 0, SIZE, SIZE), rng, n_patches=4).patch_probs
            choice = (samplers.greedy(probs) if sampling.mode == "greedy" else samplers.cassl_stage(
                probs, (*sampling.learned, sampling.stage_dimension, *self.rest(sampling)), len(sampling.learned) + 1,
                rng))
        success = bool(choice.bins[3] >= 2 and choice.values[5] > 30.0 and rng.random() < 0.9)
        return TrialRecord(trial.trial_id, "synthetic", trial.phase, trial.stage, trial.design_row, trial.object_id,
                           crop, (0, 0, SIZE, SIZE), (0, 0, SIZE, SIZE), (SIZE // 2, SIZE // 2), choice.bins,
                           choice.values, choice.rules, success, 0 if success else 1)

    @staticmethod
    def rest(sampling: Sampling) -> tuple[str, ...]:
        used = {*sampling.learned, sampling.stage_dimension}
        return tuple(n for n in ("theta", "alpha", "beta", "height", "mode", "force") if n not in used)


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
    sens = [t for t in plan if t.phase == SENSITIVITY]
    assert [t.design_row for t in sens] == list(range(14 * profile.sobol_n))
    assert [sum(t.phase == CURRICULUM and t.stage == k for t in plan) for k in range(1, 7)] == [6] * 6
    evaluation = [t for t in plan if t.phase == EVALUATION]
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
