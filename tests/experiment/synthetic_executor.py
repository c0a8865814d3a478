"""A test double of the graph's trial executor: success depends on known bins (height high and force
strong), the crop is a coloured square, and the policy's modes are played by the learner's own samplers
on the current checkpoint, as the policy server does. Records carry the current session."""

from pathlib import Path

import numpy as np

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_learner import samplers
from cassl_learner.checkpoints import load_checkpoint
from cassl_learner.datasets import TrialRecord
from cassl_learner.inference import infer

SIZE = 48
ORDER = ("theta", "alpha", "beta", "height", "mode", "force")


class Killed(Exception):
    pass


class SyntheticExecutor:
    def __init__(self, kill_after: int | None = None) -> None:
        self.calls: list[int] = []
        self.model = None
        self.kill_after = kill_after
        self.session = "synthetic"
        self.sessions: list[str] = []
        self.models: list[Path] = []

    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        self.model = load_checkpoint(checkpoint).model
        self.models.append(Path(checkpoint))

    def run_trials(self, trials, sampling):
        for trial in trials:
            yield self.run_trial(trial, sampling(trial))

    def run_trial(self, trial: PlannedTrial, sampling: Sampling) -> TrialRecord:
        if self.kill_after is not None and len(self.calls) == self.kill_after:
            raise Killed
        self.calls.append(trial.trial_id)
        self.sessions.append(self.session)
        rng = np.random.default_rng(trial.seed)
        crop = np.full((SIZE, SIZE, 3), 60 + 30 * int(trial.object_id[-1]), np.uint8)
        if sampling.mode == "quasi_random":
            choice = samplers.quasi_random(sampling.values)
        elif sampling.mode == "random":
            choice = samplers.random(rng)
        else:
            probs = infer(self.model, crop, (0, 0, SIZE, SIZE), rng, n_patches=4).patch_probs
            if sampling.mode == "greedy":
                choice = samplers.greedy(probs)
            elif sampling.mode == "epsilon_greedy":
                choice = samplers.epsilon_greedy(probs, sampling.epsilon, rng)
            else:
                order = (*sampling.learned, sampling.stage_dimension, *self.rest(sampling))
                choice = samplers.cassl_stage(probs, order, len(sampling.learned) + 1, rng)
        success = bool(choice.bins[3] >= 2 and choice.values[5] > 30.0 and rng.random() < 0.9)
        return TrialRecord(trial.trial_id, self.session, trial.phase, trial.stage, trial.design_row, trial.object_id,
                           crop, (0, 0, SIZE, SIZE), (0, 0, SIZE, SIZE), (SIZE // 2, SIZE // 2), choice.bins,
                           choice.values, choice.rules, success, 0 if success else 1)

    @staticmethod
    def rest(sampling: Sampling) -> tuple[str, ...]:
        used = {*sampling.learned, sampling.stage_dimension}
        return tuple(n for n in ORDER if n not in used)
