"""The trials a run already has: read back from the run folder's bags (unclosed ones recovered first)."""

from __future__ import annotations

from pathlib import Path

from cassl.bag.recover import needs_recovery, recover_bag
from cassl.bag.trials import load_trials
from cassl_learner.datasets import TrialRecord

RECOVERED = "-recovered"


def closed_bags(bag_dir: Path, skip: str = "") -> list[Path]:
    """The complete bags under bag_dir, after recovering each unclosed one (once) into NAME-recovered.

    `skip` names the bag the running recorder is writing."""
    if not bag_dir.is_dir():
        return []
    for bag in sorted(bag_dir.iterdir()):
        if bag.name != skip and needs_recovery(bag) and not bag.with_name(bag.name + RECOVERED).exists():
            recover_bag(bag, bag.with_name(bag.name + RECOVERED))
    return sorted(b for b in bag_dir.iterdir() if b.name != skip and (b / "metadata.yaml").is_file())


def done_trials(bag_dir: Path, session: str, skip: str = "") -> dict[int, TrialRecord]:
    """This session's trial records in the run's bags, by trial id."""
    bags = closed_bags(bag_dir, skip)
    records = load_trials(bags) if bags else []
    return {r.trial_id: r for r in records if r.session == session}
