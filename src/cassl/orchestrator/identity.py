"""A run folder's identity, RUN_DIR/run.json: which run the folder holds, wherever it lies.

Written when a run starts and read back on every resume: the session its trials are recorded under (chosen
once, the folder's name when the run began; a study's trials are recorded under seed_S/UNIT), the profile's
name, the task's kind (experiment, collect, evaluate or study) and a digest of its plan (every planned trial:
id, phase, stage, design row, object, seed, placement; a study's without its seeds, so that more replicates
are the same study). A folder moved or renamed keeps its session, so a resume finds its trials in the bags.

A folder made before the file existed adopts the one session its bags' records hold (else its name). A
resume whose folder holds another run (another profile, plan or task) is refused in one line
(ConfigError), except a plan that only grows: the recorded plan is the new plan's beginning (a collected
batch collected again with a larger one, docs/results/ablation), whose trials are the same.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from cassl_base.errors import ConfigError

RUN_FILE = "run.json"
STUDY_SESSIONS = "seed_S/UNIT"  # a study's session field: its units' sessions are cassl.experiment.study's


@dataclass(frozen=True)
class RunIdentity:
    session: str
    profile: str
    task: str
    plan: str  # plan_digest of the planned trials
    trials: int  # how many items the digest covers: planned trials (a study's: and placements)

    def describe(self) -> str:
        return f"profile {self.profile}, task {self.task}, plan {self.plan} over {self.trials} planned"


FIELDS = tuple(f.name for f in dataclasses.fields(RunIdentity))


def plan_digest(items: Sequence) -> str:
    """A digest (16 hex digits) of a plan's items (dataclasses: PlannedTrial, Placement), in order."""
    digest = hashlib.sha256()
    for item in items:
        digest.update(json.dumps(dataclasses.asdict(item), sort_keys=True).encode() + b"\n")
    return digest.hexdigest()[:16]


def read_identity(run_dir: Path) -> RunIdentity | None:
    """The identity in run_dir/run.json, None when the folder has none; ConfigError when it is unreadable."""
    path = run_dir / RUN_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
        identity = RunIdentity(**{name: data[name] for name in FIELDS})
        if not all(isinstance(v, int if name == "trials" else str) for name, v in vars(identity).items()):
            raise TypeError
        return identity
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError(f"{path}: not a run folder's identity (JSON with "
                          f"{', '.join(FIELDS)})") from None


def write_identity(run_dir: Path, identity: RunIdentity) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / RUN_FILE
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(dataclasses.asdict(identity), indent=2) + "\n")
    os.replace(tmp, path)


def adopted_session(run_dir: Path, sessions: Callable[[], Sequence[str]]) -> str:
    """An old folder's session: the one its bags' records hold (`sessions()`), else the folder's name."""
    found = list(sessions())
    return found[0] if len(found) == 1 else run_dir.name


def claim_run_folder(run_dir: Path, profile: str, task: str, items: Sequence,
                     adopt: Callable[[], str]) -> tuple[RunIdentity, RunIdentity | None]:
    """The run folder's identity for this run, written when new; ConfigError when it holds another run.

    `items` is the run's plan (what plan_digest digests); `adopt()` the session of a folder without the file
    (a study passes STUDY_SESSIONS). Returns the identity and, when the plan grew, the one it grew from."""
    plan = plan_digest(items)
    recorded = read_identity(run_dir)
    if recorded is None:
        identity = RunIdentity(adopt(), profile, task, plan, len(items))
        write_identity(run_dir, identity)
        return identity, None
    if (recorded.profile, recorded.task, recorded.plan, recorded.trials) == (profile, task, plan, len(items)):
        return recorded, None
    grows = (task == recorded.task and task != "study" and recorded.trials < len(items)
             and plan_digest(items[:recorded.trials]) == recorded.plan)
    if not grows:
        this = RunIdentity(recorded.session, profile, task, plan, len(items))
        raise ConfigError(f"{run_dir} holds another run ({RUN_FILE}: {recorded.describe()}), not this one "
                          f"({this.describe()}): resume it with its own command, or give another --run-dir")
    identity = RunIdentity(recorded.session, profile, task, plan, len(items))
    write_identity(run_dir, identity)
    return identity, recorded
