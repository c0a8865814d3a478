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
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_base.codes import Phase
from cassl_learner.curriculum import Curriculum, fixed_order, importance_first, rank
from cassl_learner.sensitivity import Indices

RANDOM_CURRICULA = {
    "random_curriculum_1": ("mode", "alpha", "theta", "beta", "force", "height"),
    "random_curriculum_2": ("beta", "force", "alpha", "height", "mode", "theta"),
}
STAGED_SPLIT = 2796 / (2796 + 350)  # the paper's on-policy batches


@dataclass(frozen=True)
class Step:
    """One data-collection step of a method, and how its model is trained afterwards."""

    label: str
    stage: int  # the model trained after the step is M_stage
    trials: tuple[PlannedTrial, ...]
    sampling: Sampling
    from_scratch: bool = False  # else fine-tuned from M_{stage-1}


@dataclass(frozen=True)
class Method:
    """A study method: a curriculum method learns in the order `curriculum(indices, source)` gives (one
    control per stage, the cassl stage policy); any other spends the budget in its own `steps(budget,
    staged_epsilon)`."""

    curriculum: Callable[[dict[str, Indices], str], Curriculum] | None = None
    steps: Callable[[Sequence[PlannedTrial], float], list[Step]] | None = None


def _other(source: str) -> str:
    return "trials" if source == "surrogate" else "surrogate"


def _random_exploration(budget: Sequence[PlannedTrial], staged_epsilon: float) -> list[Step]:
    return [Step("random exploration", 1, _as_baseline(budget, 1), Sampling("random"), from_scratch=True)]


def _staged(budget: Sequence[PlannedTrial], staged_epsilon: float) -> list[Step]:
    first = int(np.round(len(budget) * STAGED_SPLIT))
    return [Step(f"staged {k}", k, _as_baseline(part, k), Sampling("epsilon_greedy", epsilon=staged_epsilon))
            for k, part in ((1, budget[:first]), (2, budget[first:]))]


METHODS: dict[str, Method] = {  # name -> method; a new method is one entry
    "cassl": Method(curriculum=lambda indices, source: rank(indices[source])),
    "random_exploration": Method(steps=_random_exploration),
    "staged": Method(steps=_staged),
    **{name: Method(curriculum=lambda indices, source, order=order: fixed_order(order))
       for name, order in RANDOM_CURRICULA.items()},
    "importance_first": Method(curriculum=lambda indices, source: importance_first(indices[source])),
    "cassl_surrogate": Method(curriculum=lambda indices, source: rank(indices[_other(source)])),
}
CURRICULUM_METHODS = tuple(name for name, m in METHODS.items() if m.curriculum is not None)


def check_methods(names: Sequence[str]) -> tuple[str, ...]:
    """The names, checked: known and not repeated (ValueError with the known ones)."""
    unknown = [n for n in names if n not in METHODS]
    if unknown or len(set(names)) != len(names) or not names:
        raise ValueError(f"methods must be distinct names among {', '.join(METHODS)}; got {', '.join(names)}")
    return tuple(names)


def method_curriculum(method: str, indices: dict[str, Indices], source: str) -> Curriculum | None:
    """The order a curriculum method learns in (None for the others); `source` is the profile's ranking source."""
    make = METHODS[method].curriculum
    return None if make is None else make(indices, source)


def method_steps(method: str, budget: Sequence[PlannedTrial], curriculum: Curriculum | None,
                 staged_epsilon: float) -> list[Step]:
    """The method's steps over the post-batch budget (the plan's curriculum trials, in plan order)."""
    if curriculum is not None:
        return [Step(f"stage {k} ({control})", k, tuple(t for t in budget if t.stage == k),
                     Sampling("cassl_stage", stage_dimension=control, learned=curriculum.order[:k - 1]))
                for k, control in enumerate(curriculum.order, 1)]
    if any(t.phase != Phase.CURRICULUM for t in budget):
        raise ValueError("the budget is the plan's curriculum trials")
    if method not in METHODS or METHODS[method].steps is None:
        raise ValueError(f"unknown method '{method}'")
    return METHODS[method].steps(budget, staged_epsilon)


def _as_baseline(trials: Sequence[PlannedTrial], stage: int) -> tuple[PlannedTrial, ...]:
    return tuple(dataclasses.replace(t, phase=Phase.BASELINE, stage=stage) for t in trials)
