"""The resumable mechanics every experiment shares: collect a step's trials, train a stage's model.

A step's trials already in `done` (read back from the bags) are not run again; a checkpoint is reused when
it was trained on exactly this data with these settings. Algorithm 1 and the study's methods are written
in terms of these two operations.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from cassl.experiment.plan import PlannedTrial
from cassl_learner.checkpoints import CheckpointError, load_checkpoint, save_checkpoint
from cassl_learner.datasets import TrialRecord, build_dataset
from cassl_learner.training import TrainConfig, train_stage


@dataclass(frozen=True)
class Sampling:
    """How a trial's controls are chosen: a design row's values, the stage policy, greedy, epsilon-greedy or
    uniformly random (the policy server's random mode: no model)."""

    mode: str  # "quasi_random", "cassl_stage", "greedy", "epsilon_greedy" or "random"
    values: np.ndarray | None = None
    stage_dimension: str = ""
    learned: tuple[str, ...] = ()
    epsilon: float = 0.0


class TrialExecutor(Protocol):
    def run_trials(self, trials: Sequence[PlannedTrial],
                   sampling: Callable[[PlannedTrial], Sampling]) -> Iterable[TrialRecord]:
        """Run and record the trials, yielding each record as its trial ends (in any order); a trial that could
        not run is recorded with its reason, not raised."""

    def use_model(self, checkpoint: Path) -> None:
        """Make the policy answer with this checkpoint from now on."""


Progress = Callable[[str, int, int, int], None]  # (label, trials done, total, successes)


@dataclass
class Steps:
    executor: TrialExecutor
    done: dict[int, TrialRecord]
    progress: Progress

    def collect(self, label: str, trials: Sequence[PlannedTrial],
                sampling: Callable[[PlannedTrial], Sampling]) -> list[TrialRecord]:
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

    def train(self, path: Path, stage: int, records: Sequence[TrialRecord], config: TrainConfig,
              order: Sequence[str], start: Path | None) -> None:
        """M_stage at `path` on the records, fine-tuned from the checkpoint `start` (None: from scratch);
        kept if already trained on this data with this config."""
        data = build_dataset(records, config.network.input_size, patch_px=config.network.patch_px)
        try:
            if load_checkpoint(path, expect=config.network).trained_as(config, data.digest()):
                return
        except CheckpointError:
            pass
        previous = load_checkpoint(start, expect=config.network).model if start is not None else None
        label = f"training M{stage} on {len(data)} trials"
        self.progress(label, 0, 1, 0)
        model, _ = train_stage(data, config, model=previous)
        path.parent.mkdir(parents=True, exist_ok=True)
        save_checkpoint(path, model, config, data.digest(), stage, tuple(order))
        self.progress(label, 1, 1, 0)
