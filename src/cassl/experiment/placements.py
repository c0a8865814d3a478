"""The paired evaluation protocol: one fixed, seeded list of placements per test set, the same for every model.

A placement is an object, a pose (random, drawn by the sim from the placement's seed, or one of the eight
canonical orientations) and the seed of everything else in the trial (the patch draws, the planner, the
camera noise): two models evaluated on the same placement differ only in what they choose. The list depends
on the study's placement seed alone, never on a replicate's seed or on trial ids. Placements go round the
objects first (the first N of a set cover its objects evenly), so a prefix is a smaller paired evaluation.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

from cassl.experiment.plan import COMPASS, PlannedTrial
from cassl.experiment.profile import StudySettings
from cassl_base.codes import Phase


@dataclass(frozen=True)
class Placement:
    eval_set: str
    index: int  # position in its set's list
    object_id: str
    placement: str  # "random" or a compass orientation
    seed: int

    @property
    def key(self) -> str:
        return f"{self.eval_set}:{self.index}"

    def to_dict(self) -> dict:
        return asdict(self)


def placement_seed(study_seed: int, eval_set: str, index: int) -> int:
    """A placement's 32-bit seed: the study's placement seed, the set and the position only."""
    return zlib.crc32(f"placement:{study_seed}:{eval_set}:{index}".encode())


def evaluation_placements(study: StudySettings,
                          splits: Callable[[], dict[str, Sequence[str]]]) -> dict[str, list[Placement]]:
    """Each test set's list: trials_per_object rounds over its split's objects (canonical: N, NE, ... in turn)."""
    objects = splits()
    lists: dict[str, list[Placement]] = {}
    for e in study.evaluation:
        if not objects.get(e.split):
            raise ValueError(f"object split '{e.split}' of study set {e.name} is unknown or empty")
        items = [(k, obj) for k in range(e.trials_per_object) for obj in objects[e.split]]
        lists[e.name] = [
            Placement(e.name, i, obj, COMPASS[k % len(COMPASS)] if e.placement == "canonical" else "random",
                      placement_seed(study.placement_seed, e.name, i))
            for i, (k, obj) in enumerate(items)
        ]
    for name, n in study.stage_evaluation:
        if n > len(lists[name]):
            raise ValueError(f"study.stage_evaluation.{name} is {n}, but set {name} has {len(lists[name])} placements")
    return lists


def stage_placements(study: StudySettings, lists: dict[str, list[Placement]]) -> list[Placement]:
    """The smaller paired evaluation of intermediate models: the first N placements of each listed set."""
    return [p for name, n in study.stage_evaluation for p in lists[name][:n]]


def evaluation_trials(placements: Sequence[Placement], first_id: int, stage: int) -> list[PlannedTrial]:
    """Greedy evaluation trials of the model of `stage` on these placements, with ids from first_id."""
    return [PlannedTrial(first_id + i, Phase.EVALUATION, stage, -1, p.object_id, p.seed, p.placement, p.eval_set)
            for i, p in enumerate(placements)]
