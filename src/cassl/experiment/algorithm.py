"""Algorithm 1 of the paper, driven through a trial executor (the graph, or anything that runs trials).

    collect the quasi-random batch d0 -> sensitivity analysis -> curriculum -> train M0 on D = {d0}
    for stage k, control c_k of the curriculum:
        collect d_k with the stage policy of M_{k-1}; D = {D, d_k}; fine-tune M_k on D (d_k drawn 2.5x)
    evaluate the chosen models on the test sets

A step's trials may run on several robots at once (the executor's business: records come back as they
finish); the stage logic is global: a stage trains only when all of its trials are in.
Every step is resumable: trials already in `done` (read back from the run's bags) are not run again,
and a stage's checkpoint is reused when it was trained on exactly the data the stage has now.
Outputs in the run folder: indices.json, curriculum.json, checkpoints/stage_K.pt, evaluation.json.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Protocol

import numpy as np

from cassl.experiment.plan import CURRICULUM, EVALUATION, SENSITIVITY, PlannedTrial
from cassl.experiment.profile import Profile
from cassl_learner.checkpoints import CheckpointError, load_checkpoint, save_checkpoint
from cassl_learner.curriculum import Curriculum, fixed_order, rank
from cassl_learner.datasets import TrialRecord, build_dataset, design_outcomes
from cassl_learner.design import sobol_design
from cassl_learner.sensitivity import Indices, analyze, surrogate_indices
from cassl_learner.surrogates import fit_surrogate
from cassl_learner.training import train_stage

SURROGATE_N = 512  # base samples of the dense design the surrogate is analysed on


@dataclass(frozen=True)
class Sampling:
    """How a trial's controls are chosen: a design row's values, the stage policy, or the greedy policy."""

    mode: str  # "quasi_random", "cassl_stage" or "greedy"
    values: np.ndarray | None = None
    stage_dimension: str = ""
    learned: tuple[str, ...] = ()


class TrialExecutor(Protocol):
    def run_trials(self, trials: Sequence[PlannedTrial],
                   sampling: Callable[[PlannedTrial], Sampling]) -> Iterable[TrialRecord]:
        """Run and record the trials, yielding each record as its trial ends (in any order); a trial that could
        not run is recorded with its reason, not raised."""

    def use_model(self, checkpoint: Path) -> None:
        """Make the policy answer with this checkpoint from now on."""


Progress = Callable[[str, int, int, int], None]  # (label, trials done, total, successes)


@dataclass
class Algorithm1:
    profile: Profile
    plan: Sequence[PlannedTrial]
    run_dir: Path
    executor: TrialExecutor
    done: dict[int, TrialRecord]
    progress: Progress

    def run(self) -> dict:
        """Run (or resume) the whole experiment; return the evaluation summary."""
        (self.run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
        batch = self.collect_batch()
        curriculum = self._curriculum(self.design, batch)
        self._train(0, batch, curriculum)
        data = list(batch)
        for k, control in enumerate(curriculum.order, 1):
            self.executor.use_model(self._checkpoint(k - 1))
            sampling = Sampling("cassl_stage", stage_dimension=control, learned=curriculum.order[:k - 1])
            data += self._collect(f"stage {k} ({control})",
                                  [t for t in self.plan if t.phase == CURRICULUM and t.stage == k], lambda t: sampling)
            self._train(k, data, curriculum)
        return self.evaluate({stage: self._checkpoint(stage) for stage in self._evaluated_stages()})

    def collect_batch(self) -> list[TrialRecord]:
        """The plan's quasi-random batch (its Saltelli design rows), d0 of Algorithm 1."""
        return self._collect("sensitivity", [t for t in self.plan if t.phase == SENSITIVITY],
                             lambda t: Sampling("quasi_random", values=self.design.values[t.design_row]))

    @cached_property
    def design(self):
        """The profile's Saltelli design (sobol_n base samples, seeded)."""
        return sobol_design(self.profile.sobol_n, self.profile.seed)

    def _collect(self, label: str, trials: list[PlannedTrial], sampling: Callable[[PlannedTrial], Sampling]):
        """The step's records in plan order: those already done, and the rest run now."""
        ours = {t.trial_id for t in trials}
        finished = [self.done[t.trial_id] for t in trials if t.trial_id in self.done]
        if finished:
            self.progress(label, len(finished), len(trials), sum(r.success for r in finished))
        for record in self.executor.run_trials([t for t in trials if t.trial_id not in self.done], sampling):
            if record.trial_id not in ours:
                raise RuntimeError(f"the executor returned trial {record.trial_id}, not one of step {label}")
            self.done[record.trial_id] = record
            finished.append(record)
            self.progress(label, len(finished), len(trials), sum(r.success for r in finished))
        return [self.done[t.trial_id] for t in trials]

    def _curriculum(self, design, batch: list[TrialRecord]) -> Curriculum:
        y = design_outcomes(batch, len(design))
        indices = {"trials": analyze(design, y, seed=self.profile.seed)}
        if self.profile.sensitivity_source == "surrogate":
            surrogate = fit_surrogate(design.values, y)
            indices["surrogate"] = surrogate_indices(surrogate, SURROGATE_N, self.profile.seed)
        used: Indices = indices[self.profile.sensitivity_source]
        labelled = np.isfinite(y)
        _write_json(self.run_dir / "indices.json", {
            "source": self.profile.sensitivity_source, "design_rows": len(design), "labelled": int(labelled.sum()),
            "success_rate": float(np.nanmean(y)), **{k: v.to_dict() for k, v in indices.items()},
        })
        curriculum = fixed_order(self.profile.order) if self.profile.order else rank(used)
        _write_json(self.run_dir / "curriculum.json", {
            "order": list(curriculum.order), "fixed": self.profile.order is not None,
            "steps": [{"remaining": list(s.remaining), "chosen": list(s.chosen), "E": s.energy}
                      for s in curriculum.steps],
        })
        return curriculum

    def _checkpoint(self, stage: int) -> Path:
        return self.run_dir / "checkpoints" / f"stage_{stage}.pt"

    def _train(self, stage: int, records: list[TrialRecord], curriculum: Curriculum) -> None:
        """M_stage on the records so far, fine-tuned from M_{stage-1}; kept if trained on this data and config."""
        config = self.profile.train
        data = build_dataset(records, config.network.input_size)
        path = self._checkpoint(stage)
        try:
            if load_checkpoint(path, expect=config.network).trained_as(config, data.digest()):
                return
        except CheckpointError:
            pass
        previous = load_checkpoint(self._checkpoint(stage - 1), expect=config.network).model if stage else None
        self.progress(f"training M{stage} on {len(data)} trials", 0, 1, 0)
        model, _ = train_stage(data, config, model=previous)
        save_checkpoint(path, model, config, data.digest(), stage, curriculum.order)
        self.progress(f"training M{stage} on {len(data)} trials", 1, 1, 0)

    def _evaluated_stages(self) -> list[int]:
        return sorted({t.stage for t in self.plan if t.phase == EVALUATION})

    def evaluate(self, checkpoints: dict[int, Path]) -> dict:
        """The plan's evaluation trials of each model stage, greedy with checkpoints[stage]; in evaluation.json."""
        results: dict = {}
        trials = [t for t in self.plan if t.phase == EVALUATION]
        for stage in self._evaluated_stages():
            self.executor.use_model(checkpoints[stage])
            mine = [t for t in trials if t.stage == stage]
            records = self._collect(f"evaluation of M{stage}", mine, lambda t: Sampling("greedy"))
            for t, r in zip(mine, records):
                entry = results.setdefault(f"M{stage}", {}).setdefault(t.eval_set, {"trials": 0, "successes": 0})
                entry["trials"] += 1
                entry["successes"] += int(r.success)
        for sets in results.values():
            for entry in sets.values():
                entry["success_rate"] = entry["successes"] / entry["trials"]
        _write_json(self.run_dir / "evaluation.json", results)
        return results


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2))
    tmp.replace(path)
