"""Experiment profiles (config/profiles/NAME.yaml): how many trials of each kind, and how to train.

    name: quick
    seed: 0
    sensitivity: {sobol_n: 16, source: trials}      # 14 * sobol_n quasi-random trials; source trials|surrogate;
                                                    # surrogate: additive (default) | pairwise
                                                    # (cassl_learner.surrogates);
                                                    # surrogate_n: its dense design's base samples (default 512)
    curriculum: {order: auto, stage_trials: 60, epsilon_post: 0.15, epsilon_pre: 0.7}
    training: {trunk: compact, input_size: 64, epochs: 8, batch_size: 64, lr: 1.0e-4, new_weight: 2.5}
                                                    # optional: val_fraction (0.2), rotate_theta (no), frozen (no),
                                                    # patch_px (0: patches of the box's side), members (1: one
                                                    # network; K: an ensemble), keep_best (no: the last epoch)
    policy: {n_patches: 150}
    objects: {train: train}                         # object split the robot learns on
    evaluation:                                     # per test set: split, trials per object, placement
      A: {split: A, trials_per_object: 2, placement: random}
      C: {split: C, trials_per_object: 8, placement: canonical}
    trial: {timeout_s: 30, retries: 2}
    view: rgb                                       # what each trial shows viewers and bags (cassl.orchestrator.view):
                                                    # rgb (default), rgbd (also depth) or none
    study:                                          # optional: `cassl study` (see cassl.experiment.study)
      placement_seed: 1                             # the paired evaluation's placements, the same for every model
      evaluation: {A: {split: A, trials_per_object: 10, placement: random}, ...}
      stage_evaluation: {A: 20, B: 20}              # curriculum models CL1..CL5: the first N placements of a set
      staged_epsilon: 0.15                          # staged learning's on-policy exploration (epsilon-greedy)
      stability_resamples: 200                      # bootstrap resamples of the batch for the ranking's stability
      training_seeds: 3                             # M0 trained with 3 training seeds (default 1), all evaluated
      blind_baselines: true                         # a blind M0 and M0's modal control vector, evaluated (default no)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from cassl_base.errors import ConfigError
from cassl_learner.controls import NAMES
from cassl_learner.network import NetworkConfig
from cassl_learner.surrogates import SURROGATES
from cassl_learner.training import TrainConfig

PROFILE_DIR = Path(__file__).resolve().parents[3] / "config" / "profiles"
PLACEMENTS = ("random", "canonical")


VIEWS = ("rgb", "rgbd", "none")  # a profile's `view`: the frame, the frame and its depth, nothing

@dataclass(frozen=True)
class EvalSet:
    name: str
    split: str
    trials_per_object: int
    placement: str


@dataclass(frozen=True)
class StudySettings:
    """What `cassl study` adds to a profile: the paired evaluation protocol and the baselines' settings."""

    placement_seed: int
    evaluation: tuple[EvalSet, ...]
    stage_evaluation: tuple[tuple[str, int], ...]  # (set, first N placements) for the intermediate stages
    staged_epsilon: float
    stability_resamples: int = 200
    training_seeds: int = 1  # M0 trained with this many training seeds: the replicate's own and more
    blind_baselines: bool = False  # a blind M0 and M0's own most frequent control vector, held constant

    @property
    def baselines(self) -> tuple[str, ...]:
        """The replicate's extra models, each evaluated on M0's placements: M0_t1.. (M0's data and settings,
        training seed = replicate seed + 1000 k), blind, modal."""
        return (*(f"M0_t{k}" for k in range(1, self.training_seeds)),
                *(("blind", "modal") if self.blind_baselines else ()))


@dataclass(frozen=True)
class Profile:
    name: str
    seed: int
    sobol_n: int
    sensitivity_source: str
    order: tuple[str, ...] | None  # None: from the sensitivity analysis (Eqn. 2)
    stage_trials: int
    epsilon_post: float
    epsilon_pre: float
    train: TrainConfig
    n_patches: int
    train_split: str
    evaluation: tuple[EvalSet, ...]
    trial_timeout_s: float
    retries: int
    study: StudySettings | None = None
    surrogate: str = "additive"  # the surrogate's kind (cassl_learner.surrogates.SURROGATES)
    surrogate_n: int = 512  # base samples of the dense design the surrogate is analysed on
    view: str = "rgb"  # what each trial publishes for viewers: one of VIEWS (cassl.orchestrator.view)

    @property
    def sensitivity_trials(self) -> int:
        return 14 * self.sobol_n


def load_profile(name_or_path: str | Path) -> Profile:
    """A profile by name (config/profiles/NAME.yaml) or path; ConfigError with a one-line reason if bad."""
    path = Path(name_or_path)
    if not path.suffix:
        path = PROFILE_DIR / f"{name_or_path}.yaml"
    try:
        data = yaml.safe_load(path.read_text())
    except OSError:
        known = ", ".join(sorted(p.stem for p in PROFILE_DIR.glob("*.yaml")))
        raise ConfigError(f"no profile {name_or_path} (known: {known})") from None
    except yaml.YAMLError:
        raise ConfigError(f"{path}: malformed YAML") from None
    try:
        return _profile(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _profile(d: dict) -> Profile:
    sens, cur, tr, trial = d["sensitivity"], d["curriculum"], d["training"], d["trial"]
    order = None if cur.get("order", "auto") == "auto" else tuple(cur["order"])
    if order is not None and sorted(order) != sorted(NAMES):
        raise ValueError(f"curriculum.order must be 'auto' or name each of {', '.join(NAMES)} once")
    if sens.get("source", "trials") not in ("trials", "surrogate"):
        raise ValueError("sensitivity.source must be 'trials' or 'surrogate'")
    if sens.get("surrogate", "additive") not in SURROGATES:
        raise ValueError(f"sensitivity.surrogate must be one of {', '.join(SURROGATES)}")
    evaluation = _eval_sets(d["evaluation"], "evaluation")
    profile = Profile(
        name=str(d["name"]), seed=int(d["seed"]), sobol_n=int(sens["sobol_n"]),
        sensitivity_source=str(sens.get("source", "trials")), order=order, stage_trials=int(cur["stage_trials"]),
        epsilon_post=float(cur.get("epsilon_post", 0.15)), epsilon_pre=float(cur.get("epsilon_pre", 0.7)),
        train=TrainConfig(
            network=NetworkConfig(str(tr["trunk"]), int(tr["input_size"]), frozen=bool(tr.get("frozen", False)),
                                  patch_px=int(tr.get("patch_px", 0))),
            epochs=int(tr["epochs"]), batch_size=int(tr.get("batch_size", 64)), lr=float(tr.get("lr", 1e-4)),
            new_weight=float(tr.get("new_weight", 2.5)), val_fraction=float(tr.get("val_fraction", 0.2)),
            rotate_theta=bool(tr.get("rotate_theta", False)), members=int(tr.get("members", 1)),
            keep_best=bool(tr.get("keep_best", False)), seed=int(d["seed"]),
        ),
        n_patches=int(d["policy"]["n_patches"]), train_split=str(d["objects"]["train"]), evaluation=evaluation,
        trial_timeout_s=float(trial["timeout_s"]), retries=int(trial["retries"]),
        study=_study(d["study"]) if "study" in d else None, surrogate=str(sens.get("surrogate", "additive")),
        surrogate_n=int(sens.get("surrogate_n", 512)), view=str(d.get("view", "rgb")),
    )
    if profile.view not in VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}")
    if profile.surrogate_n < 2:
        raise ValueError("sensitivity.surrogate_n must be at least 2")
    if profile.sobol_n < 2 or profile.stage_trials < 1 or profile.n_patches < 1 or profile.retries < 0:
        raise ValueError("sobol_n >= 2, stage_trials >= 1, n_patches >= 1 and retries >= 0 are required")
    return profile


def _eval_sets(d: dict, where: str) -> tuple[EvalSet, ...]:
    sets = tuple(EvalSet(name, str(e["split"]), int(e["trials_per_object"]), str(e.get("placement", "random")))
                 for name, e in d.items())
    for e in sets:
        if e.placement not in PLACEMENTS or e.trials_per_object < 1:
            raise ValueError(f"{where}.{e.name}: placement must be one of {PLACEMENTS}, trials_per_object >= 1")
    return sets


def _study(d: dict) -> StudySettings:
    evaluation = _eval_sets(d["evaluation"], "study.evaluation")
    stage_evaluation = tuple((str(k), int(v)) for k, v in d.get("stage_evaluation", {}).items())
    names = {e.name for e in evaluation}
    for name, n in stage_evaluation:
        if name not in names or n < 1:
            raise ValueError(f"study.stage_evaluation.{name}: must name a set of study.evaluation, with N >= 1")
    eps = float(d.get("staged_epsilon", 0.15))
    if not 0.0 <= eps <= 1.0:
        raise ValueError("study.staged_epsilon must be in [0, 1]")
    resamples = int(d.get("stability_resamples", 200))
    if resamples < 1:
        raise ValueError("study.stability_resamples must be at least 1")
    training_seeds = int(d.get("training_seeds", 1))
    if training_seeds < 1:
        raise ValueError("study.training_seeds must be at least 1")
    return StudySettings(int(d.get("placement_seed", 1)), evaluation, stage_evaluation, eps, resamples,
                         training_seeds, bool(d.get("blind_baselines", False)))
