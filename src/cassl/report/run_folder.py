"""What a run folder of `cassl run` holds, read for the report: trials of its closed bags, profile, JSON results.

Reads only: a bag that was never closed (and has no NAME-recovered copy) is left out with a warning
instead of being recovered, so a report can be made while the run is still recording.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from cassl.bag.recover import needs_recovery
from cassl.bag.trials import check_bags, read_errors, trial_messages
from cassl.orchestrator.bags import RECOVERED
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.errors import ConfigError

TIMES = ("perception", "policy", "planning", "execution", "total")  # GraspTrial.<name>_time
RESULTS = {  # run-folder JSON file -> what its absence means
    "indices": "the sensitivity analysis has not run yet",
    "curriculum": "the curriculum has not been ranked yet",
    "evaluation": "the models have not been evaluated yet",
}


@dataclass(frozen=True)
class Trial:
    """One trial record as the report needs it; recorded is when the recorder received it (wall clock, s:
    header.stamp is robot time, which a fast-forwarding sim runs faster than the wall clock)."""

    session: str
    trial_id: int
    phase: int
    stage: int
    dimension: str
    outcome: int
    success: bool
    recorded: float
    times: dict[str, float]
    robot: str = ""  # the namespace of the robot that ran it
    object_id: str = ""
    object_yaw: float = 0.0  # placed yaw in base_link [rad]
    bins: tuple[int, ...] = ()  # the chosen controls' bins, Table I order
    box_size: tuple[int, int] = (0, 0)  # the detection box's width and height [px]


@dataclass
class RunFolder:
    """A run folder's contents; `results` holds the JSON files present, by RESULTS name; `warnings` say
    what else was left out."""

    path: Path
    profile: str | None
    bags: list[Path]
    trials: list[Trial]
    results: dict[str, dict]
    warnings: list[str] = field(default_factory=list)

    @property
    def missing(self) -> list[str]:
        return [name for name in RESULTS if name not in self.results]


def read_run_folder(path: Path) -> RunFolder:
    """The run folder at `path`; ConfigError when it is not one or its bags hold no readable trials."""
    if not path.is_dir():
        raise ConfigError(f"{path}: no such run folder")
    warnings: list[str] = []
    bags = closed_bags(path / "bags", warnings)
    profile = run_profile(path, warnings)
    results = {name: read_json(path / f"{name}.json") for name in RESULTS if (path / f"{name}.json").is_file()}
    return RunFolder(path, profile, bags, read_trials(bags), results, warnings)


def closed_bags(bag_dir: Path, warnings: list[str]) -> list[Path]:
    """The bags under bag_dir with a metadata.yaml; a warning for each unclosed bag without a recovered copy."""
    if not bag_dir.is_dir():
        raise ConfigError(f"{bag_dir}: no such folder (not a run folder of `cassl run`?)")
    for bag in sorted(bag_dir.iterdir()):
        if needs_recovery(bag) and not bag.with_name(bag.name + RECOVERED).exists():
            warnings.append(f"{bag} was not closed (recorder killed or still running): its trials are left out; "
                            f"`cassl bag recover {bag}` includes them")
    bags = sorted(b for b in bag_dir.iterdir() if (b / "metadata.yaml").is_file())
    if not bags:
        raise ConfigError(f"{bag_dir}: no closed bags")
    return bags


def read_trials(bags: list[Path]) -> list[Trial]:
    """The trials of the bags, deduplicated and sorted by (session, trial id), with their stamps and timings."""
    from cassl_learner.datasets import deduplicate, record_from_message

    check_bags(bags)
    found, details = [], {}  # details: what TrialRecord leaves out (dimension, receive time, timings, robot)
    with read_errors(bags):  # one pass: each message validated as a record and its details kept
        for msg, log_time in trial_messages(bags):
            found.append(record_from_message(msg))
            details[str(msg.session), int(msg.trial_id)] = (
                str(msg.dimension), log_time * 1e-9,
                {name: float(getattr(msg, f"{name}_time")) for name in TIMES}, str(msg.robot))
        records = deduplicate(found)
    if not records:
        raise ConfigError(f"no trial records on {TRIALS_TOPIC} in {', '.join(map(str, bags))}")
    trials = []
    for r in records:
        dimension, recorded, times, robot = details[r.key]
        trials.append(Trial(session=r.session, trial_id=r.trial_id, phase=r.phase, stage=r.stage, dimension=dimension,
                            outcome=r.outcome, success=r.success, recorded=recorded, times=times, robot=robot,
                            object_id=r.object_id, object_yaw=r.object_yaw, bins=tuple(int(b) for b in r.bins),
                            box_size=(r.bbox[2], r.bbox[3])))
    return trials


def run_profile(path: Path, warnings: list[str]) -> str | None:
    """The profile the orchestrator ran with (params/orchestrator.yaml), or None with a warning."""
    params = path / "params" / "orchestrator.yaml"
    try:
        nodes = yaml.safe_load(params.read_text())
        return str(next(iter(nodes.values()))["ros__parameters"]["profile"])
    except (OSError, yaml.YAMLError, AttributeError, KeyError, TypeError, StopIteration):
        warnings.append(f"{params}: no profile found (missing or unreadable)")
        return None


def read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: not readable JSON ({e})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a JSON object")
    return data
