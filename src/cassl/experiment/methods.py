"""The study's methods: how each spends the same trials after the shared quasi-random batch and M0.

Every method of a replicate starts from the same batch d0 and the same M0, and runs the same post-batch
trials (the plan's six stages of stage_trials each: the same objects and seeds, grouped into the method's
steps), so the methods differ only in how they choose controls and train:

- cassl: Algorithm 1, the curriculum ranked by Eqn. 2 on the profile's indices (trials or surrogate);
- cassl_surrogate: the same on the other source's indices (the surrogate's when the profile ranks the trials');
- importance_first: the controls by decreasing total effect ST of the profile's indices (beyond the paper);
- random_curriculum_1, random_curriculum_2: the paper's two random orders, learned first to last;
  each curriculum method: stage k with the cassl stage policy of M_{k-1}, M_k fine-tuned on the aggregate;
- random_exploration: uniformly random controls for the whole budget, a model trained from scratch on the
  batch and those trials together (one data set: no extra weight on new data);
- staged (Pinto & Gupta): M0's policy collects the first 2796/3146 of the budget (the paper's 2,796 of
  2,796 + 350), M1 is fine-tuned on the aggregate, M1's policy collects the rest, M2 fine-tuned again.
  "The policy samples" is epsilon-greedy: each control is the model's best bin, or with probability
  study.staged_epsilon (per control, independently) a uniformly random bin.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cassl.experiment.plan import CURRICULUM, PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_learner.curriculum import Curriculum, fixed_order, importance_first, rank
from cassl_learner.sensitivity import Indices

PHASE_BASELINE = 2  # GraspTrial.PHASE_BASELINE
RANDOM_CURRICULA = {
    "random_curriculum_1": ("mode", "alpha", "theta", "beta", "force", "height"),
    "random_curriculum_2": ("beta", "force", "alpha", "height", "mode", "theta"),
}
CURRICULUM_METHODS = ("cassl", "cassl_surrogate", "importance_first", *RANDOM_CURRICULA)
METHODS = ("cassl", "random_exploration", "staged", "random_curriculum_1", "random_curriculum_2",
           "importance_first", "cassl_surrogate")
STAGED_SPLIT = 2796 / (2796 + 350)  # the paper's on-policy batches


@dataclass(frozen=True)
class Step:
    """One data-collection step of a method, and how its model is trained afterwards."""

    label: str
    stage: int  # the model trained after the step is M_stage
    trials: tuple[PlannedTrial, ...]
    sampling: Sampling
    from_scratch: bool = False  # else fine-tuned from M_{stage-1}


def check_methods(names: Sequence[str]) -> tuple[str, ...]:
    """The names, checked: known and not repeated (ValueError with the known ones)."""
    unknown = [n for n in names if n not in METHODS]
    if unknown or len(set(names)) != len(names) or not names:
        raise ValueError(f"methods must be distinct names among {', '.join(METHODS)}; got {', '.join(names)}")
    return tuple(names)


def method_curriculum(method: str, indices: dict[str, Indices], source: str) -> Curriculum | None:
    """The order a curriculum method learns in (None for the others); `source` is the profile's ranking source."""
    if method == "cassl":
        return rank(indices[source])
    if method == "cassl_surrogate":
        return rank(indices["trials" if source == "surrogate" else "surrogate"])
    if method == "importance_first":
        return importance_first(indices[source])
    if method in RANDOM_CURRICULA:
        return fixed_order(RANDOM_CURRICULA[method])
    return None


def method_steps(method: str, budget: Sequence[PlannedTrial], curriculum: Curriculum | None,
                 staged_epsilon: float) -> list[Step]:
    """The method's steps over the post-batch budget (the plan's curriculum trials, in plan order)."""
    if curriculum is not None:
        return [Step(f"stage {k} ({control})", k, tuple(t for t in budget if t.stage == k),
                     Sampling("cassl_stage", stage_dimension=control, learned=curriculum.order[:k - 1]))
                for k, control in enumerate(curriculum.order, 1)]
    if any(t.phase != CURRICULUM for t in budget):
        raise ValueError("the budget is the plan's curriculum trials")
    if method == "random_exploration":
        return [Step("random exploration", 1, _as_baseline(budget, 1), Sampling("random"), from_scratch=True)]
    if method == "staged":
        first = int(np.round(len(budget) * STAGED_SPLIT))
        return [Step(f"staged {k}", k, _as_baseline(part, k), Sampling("epsilon_greedy", epsilon=staged_epsilon))
                for k, part in ((1, budget[:first]), (2, budget[first:]))]
    raise ValueError(f"unknown method '{method}'")


def _as_baseline(trials: Sequence[PlannedTrial], stage: int) -> tuple[PlannedTrial, ...]:
    return tuple(dataclasses.replace(t, phase=PHASE_BASELINE, stage=stage) for t in trials)
