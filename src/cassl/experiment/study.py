"""The study: every method of cassl.experiment.methods, replicated over seeds, on one paired evaluation.

    for each replicate seed s (a new batch, new training seeds; the same evaluation placements):
        collect the quasi-random batch d0, analyse it (trials and surrogate), train M0, evaluate M0
        the baselines the profile asks for: M0 retrained with other training seeds, a blind M0, M0's modal
            control vector held constant in a random patch of the box (modal) and at the box's centre (centre: the
            centre constant, the strongest policy that ignores the image), each evaluated on M0's placements
        for each method: its steps over the same post-batch trials, its models, their evaluation
        write seed_s/results.json (the compact results the report reads)

Sessions (GraspTrial.session) are `seed_S/batch`, `seed_S/BASELINE` and `seed_S/METHOD`; trial ids are unique
within each. Every evaluation keeps each placement's outcome, chosen bins, object yaw and box size, for the
report's image dependence.
Evaluation trials come from the study's placement lists (cassl.experiment.placements): every model's final
checkpoint gets the full lists, a curriculum method's intermediate models (CL1..CL5) their stage prefix.
Everything is resumable: trials in the bags are not run again, checkpoints trained on the same data and
settings are reused, so a finished method costs only the reading of its records.
Folder: STUDY/placements.json, STUDY/seed_S/{indices.json, stability.json, results.json},
STUDY/seed_S/batch/checkpoints/stage_0.pt, STUDY/seed_S/BASELINE/checkpoints/stage_0.pt,
STUDY/seed_S/METHOD/{curriculum.json, checkpoints/stage_K.pt}.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from cassl.experiment.algorithm import SURROGATE_N, batch_indices, write_curriculum, write_indices, write_json
from cassl.experiment.methods import CURRICULUM_METHODS, METHODS, method_curriculum, method_steps
from cassl.experiment.placements import Placement, evaluation_placements, evaluation_trials, stage_placements
from cassl.experiment.plan import PlannedTrial, experiment_plan
from cassl.experiment.profile import Profile
from cassl.experiment.steps import Sampling, Steps, TrialExecutor
from cassl_base.codes import Phase
from cassl_learner.baselines import modal_bins, save_constant_policy
from cassl_learner.datasets import TrialRecord, design_outcomes
from cassl_learner.design import sobol_design
from cassl_learner.stability import ranking_stability
from cassl_learner.training import TrainConfig

BATCH = "batch"


class StudyExecutor(TrialExecutor, Protocol):
    def use_session(self, session: str) -> None:
        """Record the following trials under this session."""


def replicate_profile(profile: Profile, seed: int) -> Profile:
    """The profile of replicate `seed`: its batch, plan and trainings seeded by it."""
    return dataclasses.replace(profile, seed=seed, train=dataclasses.replace(profile.train, seed=seed))


def session_name(seed: int, unit: str) -> str:
    return f"seed_{seed}/{unit}"


@dataclass(frozen=True)
class ReplicatePlan:
    """The trials of one replicate: the batch, the post-batch budget and each model's evaluation trials."""

    batch: tuple[PlannedTrial, ...]
    budget: tuple[PlannedTrial, ...]
    full: tuple[Placement, ...]
    stage_subset: tuple[Placement, ...]

    @property
    def first_eval(self) -> int:
        return len(self.batch) + len(self.budget)

    def final_evaluation(self, stage: int) -> tuple[tuple[Placement, ...], list[PlannedTrial]]:
        """A final model's (M0's, or a method's last) placements and evaluation trials: the full lists."""
        return self.full, evaluation_trials(self.full, self.first_eval, stage)

    def stage_evaluation(self, stage: int) -> tuple[tuple[Placement, ...], list[PlannedTrial]]:
        """Intermediate model `stage` (1..5) of a curriculum method: the stage prefix."""
        first = self.first_eval + len(self.full) + (stage - 1) * len(self.stage_subset)
        return self.stage_subset, evaluation_trials(self.stage_subset, first, stage)

    def trials(self, unit: str) -> int:
        """How many trials the unit (batch or a method) runs."""
        if unit == BATCH:
            return len(self.batch) + len(self.full)
        if unit not in METHODS:  # a baseline: an evaluation only
            return len(self.full)
        return len(self.budget) + len(self.full) + (5 * len(self.stage_subset) if unit in CURRICULUM_METHODS else 0)


def replicate_plan(profile: Profile, lists: dict[str, list[Placement]],
                   splits: Callable[[], dict[str, Sequence[str]]]) -> ReplicatePlan:
    plan = experiment_plan(profile, splits, eval_stages=())
    assert profile.study is not None
    return ReplicatePlan(tuple(t for t in plan if t.phase == Phase.SENSITIVITY),
                         tuple(t for t in plan if t.phase == Phase.CURRICULUM),
                         tuple(p for ps in lists.values() for p in ps), tuple(stage_placements(profile.study, lists)))


@dataclass
class Study:
    profile: Profile
    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    study_dir: Path
    executor: StudyExecutor
    done: dict[str, dict[int, TrialRecord]]  # by session, read back from the bags
    progress: Callable[[str, int, int, int], None]
    splits: Callable[[], dict[str, Sequence[str]]]

    def __post_init__(self) -> None:
        if self.profile.study is None:
            raise ValueError(f"profile {self.profile.name} has no study section")
        self.lists = evaluation_placements(self.profile.study, self.splits)
        self.plans = {s: replicate_plan(replicate_profile(self.profile, s), self.lists, self.splits)
                      for s in self.seeds}
        ours = {session_name(s, u) for s in self.seeds for u in self.units}
        self.done = defaultdict(dict, {k: v for k, v in self.done.items() if k in ours})

    @property
    def units(self) -> tuple[str, ...]:
        """What each replicate runs, in order: the batch (with M0), the baselines, the methods."""
        return (BATCH, *self.profile.study.baselines, *self.methods)

    @property
    def planned(self) -> int:
        """Every trial of the study."""
        return sum(p.trials(u) for p in self.plans.values() for u in self.units)

    def run(self) -> None:
        write_json(self.study_dir / "placements.json",
                   {"placement_seed": self.profile.study.placement_seed,
                    "sets": {name: [p.to_dict() for p in ps] for name, ps in self.lists.items()}})
        for seed in self.seeds:
            Replicate(self, seed).run()


class Replicate:
    """One seed's batch, M0 and methods (resumable), and its compact results."""

    def __init__(self, study: Study, seed: int) -> None:
        self.study, self.seed = study, seed
        self.profile = replicate_profile(study.profile, seed)
        self.plan = study.plans[seed]
        self.folder = study.study_dir / f"seed_{seed}"
        self.design = sobol_design(self.profile.sobol_n, seed)

    def _steps(self, unit: str) -> Steps:
        session = session_name(self.seed, unit)
        self.study.executor.use_session(session)
        return Steps(self.study.executor, self.study.done[session],
                     lambda label, *a: self.study.progress(f"seed {self.seed} {unit}: {label}", *a))

    def _timed(self, unit: str, started: float, trials_before: int) -> dict:
        """Add this process's wall time and trials for the unit to seed_S/timing.json (resumes add up)."""
        path = self.folder / "timing.json"
        timing = json.loads(path.read_text()) if path.is_file() else {}
        entry = timing.setdefault(unit, {"seconds": 0.0, "trials_run": 0})
        entry["seconds"] = round(entry["seconds"] + time.monotonic() - started, 1)
        entry["trials_run"] += len(self.study.done[session_name(self.seed, unit)]) - trials_before
        return write_json(path, timing)

    def run(self) -> None:
        started, before = time.monotonic(), len(self.study.done[session_name(self.seed, BATCH)])
        steps = self._steps(BATCH)
        design = self.design
        batch = steps.collect("quasi-random batch", self.plan.batch,
                              lambda t: Sampling("quasi_random", values=design.values[t.design_row]))
        indices = batch_indices(design, batch, self.seed, ("trials", "surrogate"), self.profile.surrogate,
                                self.profile.surrogate_n)
        written = write_indices(self.folder / "indices.json", self.profile.sensitivity_source, design, batch, indices)
        stability = self._stability(batch)
        m0 = self.folder / BATCH / "checkpoints" / "stage_0.pt"
        steps.train(m0, 0, batch, self.profile.train, (), None)
        train = set(self.study.splits()[self.profile.train_split])
        results = {"seed": self.seed, "profile": self.profile.name,
                   "sensitivity_source": self.profile.sensitivity_source,
                   "novel_sets": [name for name, ps in self.study.lists.items()
                                  if not {p.object_id for p in ps} & train],
                   "indices": written, "stability": stability,
                   "batch": _tally(batch), "M0": self._evaluate(steps, m0, 0, self.plan.final_evaluation(0)),
                   "methods": {}}
        self._timed(BATCH, started, before)
        if self.profile.study.baselines:
            results["baselines"] = {}
        for unit in self.profile.study.baselines:
            started, before = time.monotonic(), len(self.study.done[session_name(self.seed, unit)])
            results["baselines"][unit] = self._baseline(unit, batch, results["M0"])
            results["timing"] = self._timed(unit, started, before)
            write_json(self.folder / "results.json", results)
        for method in self.study.methods:
            started, before = time.monotonic(), len(self.study.done[session_name(self.seed, method)])
            results["methods"][method] = self._method(method, batch, indices, m0)
            results["timing"] = self._timed(method, started, before)
            write_json(self.folder / "results.json", results)

    def _stability(self, batch: list[TrialRecord]) -> dict:
        path = self.folder / "stability.json"
        if path.is_file():
            return json.loads(path.read_text())
        y = design_outcomes(batch, len(self.design))
        n = self.profile.study.stability_resamples
        stability = {source: ranking_stability(self.design, y, source, n, self.seed, SURROGATE_N,
                                               self.profile.surrogate)
                     for source in ("trials", "surrogate")}
        write_json(path, stability)
        return stability

    def _baseline(self, unit: str, batch: list[TrialRecord], m0: dict) -> dict:
        """Train (or make) and evaluate one baseline on M0's placements."""
        steps = self._steps(unit)
        path = self.folder / unit / "checkpoints" / "stage_0.pt"
        config = self._baseline_config(unit)
        if config is None:  # modal, centre: M0's most frequent greedy vector, in a random patch or at the centre
            path.parent.mkdir(parents=True, exist_ok=True)
            train = self.profile.train
            if unit == "centre":
                train = dataclasses.replace(train, network=dataclasses.replace(train.network, centre_patch=True))
            save_constant_policy(path, train, modal_bins(np.array([b for s in m0["sets"].values() for b in s["bins"]])))
        else:
            steps.train(path, 0, batch, config, (), None)
        return {**self._evaluate(steps, path, 0, self.plan.final_evaluation(0)),
                "training_seed": None if config is None else config.seed}

    def _baseline_config(self, unit: str) -> TrainConfig | None:
        """A trained baseline's settings (M0's, blind or with another training seed); None for the constant ones."""
        train = self.profile.train
        if unit in ("modal", "centre"):
            return None
        if unit == "blind":
            return dataclasses.replace(train, network=dataclasses.replace(train.network, blind=True))
        return dataclasses.replace(train, seed=self.seed + 1000 * int(unit.removeprefix("M0_t")))

    def _method(self, method: str, batch: list[TrialRecord], indices: dict, m0: Path) -> dict:
        steps = self._steps(method)
        folder = self.folder / method
        curriculum = method_curriculum(method, indices, self.profile.sensitivity_source)
        written = (write_curriculum(folder / "curriculum.json", curriculum, fixed=not curriculum.steps)
                   if curriculum is not None else None)
        order = curriculum.order if curriculum is not None else ()
        data, model, stages = list(batch), m0, []
        for step in method_steps(method, self.plan.budget, curriculum, self.profile.study.staged_epsilon):
            if step.sampling.mode != "random":
                self.study.executor.use_model(model)
            records = steps.collect(step.label, step.trials, lambda t, s=step.sampling: s)
            data += records
            config = self.profile.train
            if step.from_scratch:
                config = dataclasses.replace(config, new_weight=1.0)
            path = folder / "checkpoints" / f"stage_{step.stage}.pt"
            steps.train(path, step.stage, data, config, order, None if step.from_scratch else model)
            model = path
            stages.append({"label": step.label, "stage": step.stage, **_tally(records)})
        final = stages[-1]["stage"]
        models = {f"M{final}": self._evaluate(steps, model, final, self.plan.final_evaluation(final))}
        if curriculum is not None:
            for k in range(1, final):
                models[f"M{k}"] = self._evaluate(steps, folder / "checkpoints" / f"stage_{k}.pt", k,
                                                 self.plan.stage_evaluation(k))
        return {"order": list(order), "curriculum": written, "steps": stages, "final": f"M{final}", "models": models}

    def _evaluate(self, steps: Steps, checkpoint: Path, stage: int,
                  evaluation: tuple[Sequence[Placement], list[PlannedTrial]]) -> dict:
        """The model's greedy outcomes on the placements, by set, in placement order."""
        placements, trials = evaluation
        self.study.executor.use_model(checkpoint)
        records = steps.collect(f"evaluation of M{stage}", trials, lambda t: Sampling("greedy"))
        by_set: dict[str, dict[str, list]] = {}
        for placement, record in zip(placements, records):
            entry = by_set.setdefault(placement.eval_set, {"index": [], "success": [], "outcome": [], "object": [],
                                                           "bins": [], "yaw": [], "box": []})
            entry["index"].append(placement.index)
            entry["success"].append(int(record.success))
            entry["outcome"].append(int(record.outcome))
            entry["object"].append(record.object_id)
            entry["bins"].append([int(b) for b in record.bins])
            entry["yaw"].append(round(float(record.object_yaw), 4))
            entry["box"].append([int(record.bbox[2]), int(record.bbox[3])])
        return {"stage": stage, "checkpoint": str(checkpoint.relative_to(self.study.study_dir)), "sets": by_set}


def _tally(records: Sequence[TrialRecord]) -> dict:
    return {"trials": len(records), "successes": int(sum(r.success for r in records)),
            "success": [int(r.success) for r in records]}
