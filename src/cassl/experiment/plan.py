"""The trial plan: every trial of an experiment, fixed in advance from the profile and its seed.

Trial ids are positions in the plan, so a resumed run knows from the ids in its bags which trials are
done. The plan does not depend on any outcome: the curriculum decides which control a stage learns,
not which trials it runs (stage k's trials are the same whatever control k is).
"""

from __future__ import annotations

import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from cassl.experiment.profile import Profile
from cassl_base.codes import Phase

COMPASS = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")


@dataclass(frozen=True)
class PlannedTrial:
    trial_id: int
    phase: int
    stage: int  # curriculum stage k (0: sensitivity); for evaluation, the model's stage
    design_row: int  # -1 outside the sensitivity batch
    object_id: str
    seed: int
    placement: str = "random"  # or a compass orientation (N, NE, ...) for canonical evaluation
    eval_set: str = ""


def trial_seed(profile_seed: int, trial_id: int) -> int:
    """A per-trial seed (32 bits) that depends only on the profile's seed and the trial id."""
    return zlib.crc32(f"{profile_seed}:{trial_id}".encode())


def experiment_plan(profile: Profile, splits: Callable[[], dict[str, Sequence[str]]],
                    eval_stages: Sequence[int] = (0, 6)) -> list[PlannedTrial]:
    """Sensitivity batch, then each of the six stages, then each evaluation set for each model in eval_stages.

    `splits()` maps split names to object ids (cassl.experiment.objects.object_splits: config/objects.yaml).
    """
    objects = splits()
    for name in {profile.train_split, *(e.split for e in profile.evaluation)}:
        if name not in objects or not objects[name]:
            raise ValueError(f"object split '{name}' is unknown or empty")
    rng = np.random.default_rng(profile.seed)
    train = list(objects[profile.train_split])
    plan: list[PlannedTrial] = []

    def add(phase: int, stage: int, design_row: int, object_id: str, placement: str = "random",
            eval_set: str = "") -> None:
        tid = len(plan)
        plan.append(PlannedTrial(tid, phase, stage, design_row, object_id, trial_seed(profile.seed, tid), placement,
                                 eval_set))

    for row in range(profile.sensitivity_trials):
        add(Phase.SENSITIVITY, 0, row, train[int(rng.integers(len(train)))])
    for stage in range(1, 7):
        for _ in range(profile.stage_trials):
            add(Phase.CURRICULUM, stage, -1, train[int(rng.integers(len(train)))])
    for model_stage in eval_stages:
        for e in profile.evaluation:
            for object_id in objects[e.split]:
                for k in range(e.trials_per_object):
                    placement = COMPASS[k % len(COMPASS)] if e.placement == "canonical" else "random"
                    add(Phase.EVALUATION, model_stage, -1, object_id, placement, e.name)
    return plan
