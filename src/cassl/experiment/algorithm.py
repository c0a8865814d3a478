"""Algorithm 1 of the paper, driven through a trial executor (the graph, or anything that runs trials).

    collect the quasi-random batch d0 -> sensitivity analysis -> curriculum -> train M0 on D = {d0}
    for stage k, control c_k of the curriculum:
        collect d_k with the stage policy of M_{k-1}; D = {D, d_k}; fine-tune M_k on D (d_k drawn 2.5x)
    evaluate the chosen models on the test sets

A step's trials may run on several robots at once (the executor's business: records come back as they
finish); the stage logic is global: a stage trains only when all of its trials are in.
Every step is resumable (cassl.experiment.steps): trials already in `done` (read back from the run's bags)
are not run again, and a stage's checkpoint is reused when it was trained on exactly the data it has now.
Outputs in the run folder: indices.json, curriculum.json, checkpoints/stage_K.pt, evaluation.json.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.profile import Profile
from cassl.experiment.steps import Progress, Sampling, Steps, TrialExecutor
from cassl_base.codes import Phase
from cassl_learner.curriculum import Curriculum, fixed_order, rank
from cassl_learner.datasets import TrialRecord, design_outcomes
from cassl_learner.design import Design, sobol_design
from cassl_learner.sensitivity import Indices, analyze, surrogate_indices
from cassl_learner.surrogates import fit

SURROGATE_N = 512  # base samples of the dense design of each bootstrap refit in the study's ranking stability


@dataclass
class Algorithm1:
    profile: Profile
    plan: Sequence[PlannedTrial]
    run_dir: Path
    executor: TrialExecutor
    done: dict[int, TrialRecord]
    progress: Progress
    steps: Steps = field(init=False)

    def __post_init__(self) -> None:
        self.steps = Steps(self.executor, self.done, self.progress)

    def run(self) -> dict:
        """Run (or resume) the whole experiment; return the evaluation summary."""
        batch = self.collect_batch()
        curriculum = self._curriculum(batch)
        self.steps.train(self._checkpoint(0), 0, batch, self.profile.train, curriculum.order, None)
        data = list(batch)
        for k, control in enumerate(curriculum.order, 1):
            self.executor.use_model(self._checkpoint(k - 1))
            sampling = Sampling("cassl_stage", stage_dimension=control, learned=curriculum.order[:k - 1])
            data += self.steps.collect(f"stage {k} ({control})",
                                       [t for t in self.plan if t.phase == Phase.CURRICULUM and t.stage == k],
                                       lambda t: sampling)
            self.steps.train(self._checkpoint(k), k, data, self.profile.train, curriculum.order,
                             self._checkpoint(k - 1))
        return self.evaluate({stage: self._checkpoint(stage) for stage in self._evaluated_stages()})

    def collect_batch(self) -> list[TrialRecord]:
        """The plan's quasi-random batch (its Saltelli design rows), d0 of Algorithm 1."""
        return self.steps.collect("sensitivity", [t for t in self.plan if t.phase == Phase.SENSITIVITY],
                                  lambda t: Sampling("quasi_random", values=self.design.values[t.design_row]))

    @cached_property
    def design(self) -> Design:
        """The profile's Saltelli design (sobol_n base samples, seeded)."""
        return sobol_design(self.profile.sobol_n, self.profile.seed)

    def _curriculum(self, batch: list[TrialRecord]) -> Curriculum:
        sources = ("trials", "surrogate") if self.profile.sensitivity_source == "surrogate" else ("trials",)
        indices = batch_indices(self.design, batch, self.profile.seed, sources, self.profile.surrogate,
                                self.profile.surrogate_n)
        write_indices(self.run_dir / "indices.json", self.profile.sensitivity_source, self.design, batch, indices)
        used = indices[self.profile.sensitivity_source]
        curriculum = fixed_order(self.profile.order) if self.profile.order else rank(used)
        write_curriculum(self.run_dir / "curriculum.json", curriculum, fixed=self.profile.order is not None)
        return curriculum

    def _checkpoint(self, stage: int) -> Path:
        return self.run_dir / "checkpoints" / f"stage_{stage}.pt"

    def _evaluated_stages(self) -> list[int]:
        return sorted({t.stage for t in self.plan if t.phase == Phase.EVALUATION})

    def evaluate(self, checkpoints: dict[int, Path]) -> dict:
        """The plan's evaluation trials of each model stage, greedy with checkpoints[stage]; in evaluation.json."""
        results: dict = {}
        trials = [t for t in self.plan if t.phase == Phase.EVALUATION]
        for stage in self._evaluated_stages():
            self.executor.use_model(checkpoints[stage])
            mine = [t for t in trials if t.stage == stage]
            records = self.steps.collect(f"evaluation of M{stage}", mine, lambda t: Sampling("greedy"))
            for t, r in zip(mine, records):
                entry = results.setdefault(f"M{stage}", {}).setdefault(t.eval_set, {"trials": 0, "successes": 0})
                entry["trials"] += 1
                entry["successes"] += int(r.success)
        for sets in results.values():
            for entry in sets.values():
                entry["success_rate"] = entry["successes"] / entry["trials"]
        write_json(self.run_dir / "evaluation.json", results)
        return results


def batch_indices(design: Design, batch: Sequence[TrialRecord], seed: int, sources: Sequence[str],
                  surrogate: str, surrogate_n: int) -> dict[str, Indices]:
    """Sobol indices of the batch's outcomes: from the trials, and/or from a surrogate of that kind
    (cassl_learner.surrogates) fitted to them and analysed on a dense design of surrogate_n base samples."""
    y = design_outcomes(batch, len(design))
    indices = {"trials": analyze(design, y, seed=seed)} if "trials" in sources else {}
    if "surrogate" in sources:
        indices["surrogate"] = surrogate_indices(fit(surrogate, design.values, y), surrogate_n, seed)
    return indices


def write_indices(path: Path, source: str, design: Design, batch: Sequence[TrialRecord],
                  indices: dict[str, Indices]) -> dict:
    y = design_outcomes(batch, len(design))
    return write_json(path, {"source": source, "design_rows": len(design), "labelled": int(np.isfinite(y).sum()),
                             "success_rate": float(np.nanmean(y)), **{k: v.to_dict() for k, v in indices.items()}})


def write_curriculum(path: Path, curriculum: Curriculum, fixed: bool) -> dict:
    return write_json(path, {"order": list(curriculum.order), "fixed": fixed,
                             "steps": [{"remaining": list(s.remaining), "chosen": list(s.chosen), "E": s.energy}
                                       for s in curriculum.steps]})


def write_json(path: Path, data: dict) -> dict:
    """Write atomically (a temporary file renamed over the old one); return what was written, as read back."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    text = json.dumps(data, indent=2)
    tmp.write_text(text)
    tmp.replace(path)
    return json.loads(text)
