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
    return done_by_session(bag_dir, skip).get(session, {})


def done_by_session(bag_dir: Path, skip: str = "") -> dict[str, dict[int, TrialRecord]]:
    """Every trial record in the run's bags, by session and trial id."""
    bags = closed_bags(bag_dir, skip)
    sessions: dict[str, dict[int, TrialRecord]] = {}
    for r in load_trials(bags) if bags else []:
        sessions.setdefault(r.session, {})[r.trial_id] = r
    return sessions
