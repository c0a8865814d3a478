"""What the orchestrator runs once the graph is up, by its `task` parameter: `experiment` (the whole of
Algorithm 1), `collect` (only its quasi-random batch), `evaluate` (the profile's evaluation sets with one
checkpoint) or `study` (cassl.experiment.study over methods and seeds, sessions seed_S/UNIT). Each resumes from
the trials already in the run folder's bags, under the session of the folder's identity (identity.py:
RUN_DIR/run.json, never the folder's path)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from cassl.experiment.algorithm import Algorithm1
from cassl.experiment.methods import check_methods
from cassl.experiment.objects import object_splits
from cassl.experiment.placements import evaluation_placements
from cassl.experiment.plan import PlannedTrial, experiment_plan
from cassl.experiment.profile import Profile
from cassl.experiment.study import Study, replicate_plan, replicate_profile
from cassl.orchestrator.bags import done_by_session, done_trials
from cassl.orchestrator.identity import STUDY_SESSIONS, RunIdentity, adopted_session, claim_run_folder
from cassl.orchestrator.progress import ProgressLines
from cassl.orchestrator.robots import RobotPool
from cassl_base.codes import Phase
from cassl_base.errors import ConfigError
from cassl_learner.checkpoints import CheckpointError, load_checkpoint

TASKS = ("experiment", "collect", "evaluate", "study")


@dataclass
class Task:
    """One task over a run folder; `current_bag` is the bag this launch's recorder writes, not read back.
    `claim()` checks the folder's identity (RUN_DIR/run.json) and sets the session from it."""

    name: str
    profile: Profile
    run_dir: Path
    bag_dir: Path
    current_bag: str = ""
    checkpoint: Path | None = None  # evaluate: the model
    study_methods: tuple[str, ...] = ()
    study_seeds: tuple[int, ...] = ()
    eval_stage: int = field(init=False, default=-1)  # evaluate: the checkpoint's stage
    session: str = field(init=False, default="")  # set by claim(): the run's, from its identity
    grown_from: RunIdentity | None = field(init=False, default=None)  # claim(): the identity a larger plan replaced

    def __post_init__(self) -> None:
        """Checked at the node's start: a bad task, checkpoint or method list stops it at once."""
        if self.name not in TASKS:
            raise ConfigError(f"task must be one of {', '.join(TASKS)}, not '{self.name}'")
        if self.name == "evaluate":
            try:
                self.eval_stage = load_checkpoint(self.checkpoint).stage
            except CheckpointError as exc:
                raise ConfigError(str(exc)) from None
        if self.name == "study":
            try:
                self.study_methods = check_methods(list(self.study_methods))
            except ValueError as exc:
                raise ConfigError(str(exc)) from None
            if self.profile.study is None:
                raise ConfigError(f"profile {self.profile.name} has no study section")

    def plan(self) -> list[PlannedTrial]:
        if self.name == "experiment":
            return experiment_plan(self.profile, object_splits)
        if self.name == "collect":
            return [t for t in experiment_plan(self.profile, object_splits) if t.phase == Phase.SENSITIVITY]
        return [t for t in experiment_plan(self.profile, object_splits, eval_stages=(self.eval_stage,))
                if t.phase == Phase.EVALUATION]

    def plan_items(self) -> list:
        """What the identity's plan digest covers: the plan; a study's, that of a replicate (seed 0, its
        batch and post-batch trials) and the placement lists, the same whatever the seeds."""
        if self.name != "study":
            return self.plan()
        lists = evaluation_placements(self.profile.study, object_splits)
        replicate = replicate_plan(replicate_profile(self.profile, 0), lists, object_splits)
        return [*replicate.batch, *replicate.budget, *replicate.full, *replicate.stage_subset]

    def claim(self) -> RunIdentity:
        """The run folder's identity, written when new (an old folder adopts its bags' one session); ConfigError
        when the folder holds another run. Sets `session`."""
        def adopt() -> str:
            if self.name == "study":
                return STUDY_SESSIONS
            return adopted_session(self.run_dir, lambda: list(done_by_session(self.bag_dir, self.current_bag)))

        identity, self.grown_from = claim_run_folder(self.run_dir, self.profile.name, self.name, self.plan_items(),
                                                     adopt)
        self.session = identity.session
        return identity

    def run(self, robots: RobotPool, say: Callable[[str], None]) -> None:
        """Run (or resume) the task on the robots, reporting progress lines with `say`."""
        if not self.session:
            self.claim()
        if self.name == "study":
            return self._study(robots, say)
        plan = self.plan()
        robots.use_session(self.session)
        done = done_trials(self.bag_dir, self.session, self.current_bag)
        say(f"profile {self.profile.name}, task {self.name}, session {self.session}: {len(plan)} planned trials, "
            f"{len(done)} already in the bags of {self.run_dir}")
        algorithm = Algorithm1(self.profile, plan, self.run_dir, robots, done,
                               ProgressLines(say, done, len(plan)))
        if self.name == "collect":
            batch = algorithm.collect_batch()
            say(f"collect done: {len(batch)} trials, success {sum(r.success for r in batch)}")
            return
        results = (algorithm.run() if self.name == "experiment" else
                   algorithm.evaluate({self.eval_stage: self.checkpoint}))
        summary = ", ".join(f"{model} {name} {entry['success_rate']:.0%}" for model, sets in results.items()
                            for name, entry in sets.items())
        say(f"{self.name} done: evaluation {summary}")

    def _study(self, robots: RobotPool, say: Callable[[str], None]) -> None:
        study = Study(self.profile, self.study_methods, self.study_seeds, self.run_dir, robots,
                      done_by_session(self.bag_dir, self.current_bag), lambda *a: None, object_splits)
        counted = _Counted(study.done)
        study.progress = ProgressLines(say, counted, study.planned)
        say(f"profile {self.profile.name}, study of {', '.join(self.study_methods)} over seeds "
            f"{', '.join(map(str, self.study_seeds))}: {study.planned} planned trials, {len(counted)} already in "
            f"the bags of {self.run_dir}")
        study.run()
        say("study done")


class _Counted:
    """The trials done in all sessions, as one count (for the progress lines)."""

    def __init__(self, sessions: dict[str, dict]) -> None:
        self.sessions = sessions

    def __len__(self) -> int:
        return sum(len(d) for d in self.sessions.values())
