"""The study: each method's steps and sampling, the pairing of evaluations, and resuming after a kill.

The executor is the synthetic test double; the profile is tiny (56 batch trials, stages of 6 trials).
"""

import dataclasses
import json
from collections import Counter

import numpy as np
import pytest
from synthetic_executor import Killed, SyntheticExecutor

from cassl.experiment.methods import METHODS, RANDOM_CURRICULA, STAGED_SPLIT, method_steps
from cassl.experiment.placements import evaluation_placements
from cassl.experiment.plan import experiment_plan
from cassl.experiment.profile import load_profile
from cassl.experiment.study import Study, session_name
from cassl_base.codes import Phase
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.controls import NAMES
from cassl_learner.curriculum import fixed_order, importance_first
from cassl_learner.sensitivity import Indices

SPLITS = {"train": [f"t{i}" for i in range(6)], "A": [f"t{i}" for i in range(3)], "B": ["b0", "b1", "b2"]}


@pytest.fixture
def profile():
    return load_profile("tiny")


def study(profile, folder, executor, methods=METHODS, seeds=(0,), done=None):
    lines = []
    s = Study(profile, tuple(methods), tuple(seeds), folder, executor, dict(done or {}),
              lambda *a: lines.append(a), lambda: SPLITS)
    return s, lines


def budget(profile):
    return [t for t in experiment_plan(profile, lambda: SPLITS, eval_stages=()) if t.phase == Phase.CURRICULUM]


def test_methods_split_the_same_budget_into_their_steps(profile):
    trials = budget(profile)
    cassl = method_steps("cassl", trials, fixed_order(NAMES), 0.15)
    assert [s.stage for s in cassl] == [1, 2, 3, 4, 5, 6]
    assert [s.sampling.stage_dimension for s in cassl] == list(NAMES)
    assert cassl[2].sampling.learned == NAMES[:2] and cassl[2].sampling.mode == "cassl_stage"
    assert [t for s in cassl for t in s.trials] == trials
    (explore,) = method_steps("random_exploration", trials, None, 0.15)
    assert explore.from_scratch and explore.sampling.mode == "random" and len(explore.trials) == len(trials)
    assert {t.phase for t in explore.trials} == {Phase.BASELINE} and [t.seed for t in explore.trials] == [
        t.seed for t in trials]
    staged = method_steps("staged", trials, None, 0.2)
    assert [len(s.trials) for s in staged] == [round(36 * STAGED_SPLIT), 36 - round(36 * STAGED_SPLIT)] == [32, 4]
    assert all(s.sampling.mode == "epsilon_greedy" and s.sampling.epsilon == 0.2 and not s.from_scratch
               for s in staged)


def test_importance_first_orders_by_total_effect():
    st = np.array([0.1, 0.5, 0.05, 0.3, 0.0, 0.3])
    indices = Indices(s1=st / 2, st=st, s2=np.zeros((6, 6)))
    assert importance_first(indices).order == ("alpha", "height", "force", "theta", "beta", "mode")


def test_placements_are_fixed_by_the_placement_seed_and_go_round_the_objects_first(profile):
    lists = evaluation_placements(profile.study, lambda: SPLITS)
    assert [p.object_id for p in lists["A"]] == ["t0", "t1", "t2"]
    assert [p.placement for p in lists["C"]] == ["N", "N", "N"]
    again = evaluation_placements(profile.study, lambda: SPLITS)
    assert lists == again
    other = evaluation_placements(dataclasses.replace(profile.study, placement_seed=2), lambda: SPLITS)
    assert [p.seed for p in other["A"]] != [p.seed for p in lists["A"]]


def test_a_study_runs_every_method_on_the_same_placements(profile, tmp_path):
    executor = SyntheticExecutor()
    s, lines = study(profile, tmp_path, executor)
    s.run()
    sessions = Counter(executor.sessions)
    plan = s.plans[0]
    assert sessions == {session_name(0, u): plan.trials(u) for u in ("batch", *METHODS)}
    assert sum(sessions.values()) == s.planned
    results = json.loads((tmp_path / "seed_0" / "results.json").read_text())
    assert set(results["methods"]) == set(METHODS)
    m0 = results["M0"]["sets"]
    for method, r in results["methods"].items():
        final = r["models"][r["final"]]["sets"]
        assert {k: v["index"] for k, v in final.items()} == {k: v["index"] for k, v in m0.items()}, method
        assert sum(st["trials"] for st in r["steps"]) == 36
    assert results["methods"]["random_curriculum_1"]["order"] == list(RANDOM_CURRICULA["random_curriculum_1"])
    assert results["methods"]["random_exploration"]["final"] == "M1"
    assert results["methods"]["staged"]["final"] == "M2" and set(results["methods"]["staged"]["models"]) == {"M2"}
    assert set(results["methods"]["cassl"]["models"]) == {f"M{k}" for k in range(1, 7)}
    assert len(results["methods"]["cassl"]["models"]["M3"]["sets"]["A"]["index"]) == 2  # the stage prefix
    # the greedy evaluation trials of every model use the placement's own seed: identical trials, other models
    evaluated = [t for t in plan.final_evaluation(0)[1]]
    assert {t.phase for t in evaluated} == {Phase.EVALUATION}
    assert [t.seed for t in evaluated] == [p.seed for p in plan.full]
    # random exploration is trained from scratch; staged fine-tunes twice from M0
    scratch = load_checkpoint(tmp_path / "seed_0" / "random_exploration" / "checkpoints" / "stage_1.pt")
    assert scratch.train.new_weight == 1.0
    staged = tmp_path / "seed_0" / "staged" / "checkpoints"
    assert (staged / "stage_1.pt").is_file() and (staged / "stage_2.pt").is_file()
    assert results["stability"]["trials"]["resamples"] == 10
    assert any("seed 0 cassl: stage 1" in line[0] for line in lines)


def test_a_killed_study_resumes_without_running_a_trial_twice(profile, tmp_path):
    methods = ("cassl", "random_exploration")
    first = SyntheticExecutor(kill_after=150)
    s, _ = study(profile, tmp_path, first, methods)
    with pytest.raises(Killed):
        s.run()
    done = {k: dict(v) for k, v in s.done.items()}
    assert sum(map(len, done.values())) == 150
    second = SyntheticExecutor()
    s2, _ = study(profile, tmp_path, second, methods, done=done)
    s2.run()
    ran = Counter(zip(first.sessions, first.calls)) + Counter(zip(second.sessions, second.calls))
    assert max(ran.values()) == 1 and sum(ran.values()) == s2.planned
    # a finished study run again runs nothing and trains nothing
    third = SyntheticExecutor()
    s3, lines = study(profile, tmp_path, third, methods, done={k: dict(v) for k, v in s2.done.items()})
    s3.run()
    assert third.calls == [] and not any(line[0].endswith("started") or "training" in line[0] for line in lines)


def test_a_study_evaluates_its_baselines_on_m0s_placements(profile, tmp_path):
    settings = dataclasses.replace(profile.study, training_seeds=3, blind_baselines=True)
    profile = dataclasses.replace(profile, study=settings)
    assert settings.baselines == ("M0_t1", "M0_t2", "blind", "modal", "centre")
    executor = SyntheticExecutor()
    s, _ = study(profile, tmp_path, executor, methods=("random_exploration",))
    s.run()
    plan = s.plans[0]
    assert Counter(executor.sessions) == {session_name(0, u): plan.trials(u)
                                          for u in ("batch", *settings.baselines, "random_exploration")}
    assert sum(Counter(executor.sessions).values()) == s.planned
    results = json.loads((tmp_path / "seed_0" / "results.json").read_text())
    m0 = results["M0"]["sets"]
    baselines = results["baselines"]
    assert list(baselines) == list(settings.baselines)
    for name, b in baselines.items():  # every baseline on M0's placements, in M0's order
        assert {k: v["index"] for k, v in b["sets"].items()} == {k: v["index"] for k, v in m0.items()}, name
    assert [baselines[n]["training_seed"] for n in settings.baselines] == [1000, 2000, 0, None, None]
    folder = tmp_path / "seed_0"
    assert load_checkpoint(folder / "M0_t2" / "checkpoints" / "stage_0.pt").train.seed == 2000
    assert load_checkpoint(folder / "blind" / "checkpoints" / "stage_0.pt").train.network.blind
    # the modal baseline is M0's most frequent greedy vector, chosen on every placement
    chosen = np.array([b for v in m0.values() for b in v["bins"]])
    modal = [int(np.bincount(chosen[:, i]).argmax()) for i in range(6)]
    assert all(b == modal for v in baselines["modal"]["sets"].values() for b in v["bins"])
    # the centre constant is the same vector, scored at the box's centre alone
    assert all(b == modal for v in baselines["centre"]["sets"].values() for b in v["bins"])
    network = {u: load_checkpoint(folder / u / "checkpoints" / "stage_0.pt").train.network for u in ("modal", "centre")}
    assert network["centre"].centre_patch and not network["modal"].centre_patch
    assert all(len(v["yaw"]) == len(v["box"]) == len(v["index"]) for v in m0.values())
