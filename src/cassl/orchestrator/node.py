"""`orchestrator`: runs (or resumes) Algorithm 1 through the graph, then finishes, which stops the graph.

Parameters (config/orchestrator.yaml): run_dir (the run folder; its name is the session), profile (name or
path), task (experiment: the whole of Algorithm 1; collect: only its quasi-random batch; evaluate: the
profile's evaluation sets with one checkpoint; study: cassl.experiment.study over study_methods and
study_seeds, sessions seed_S/UNIT), checkpoint (for evaluate), bag_dir (under run_dir),
current_bag (the bag the recorder of this launch writes, not read back), robots (the robots' namespaces:
[""] for the one robot of the root namespace, ["/robot_0", "/robot_1", ...] for several), timeout_* (seconds
per try of each call), startup_timeout and judge (scene: the sim's truth; sensed: what a
real robot senses, cassl_base.judge).
A worker thread waits for the graph, reads the trials already in the bags, builds the fixed plan and runs
Algorithm 1 with a RobotPool of one GraphExecutor per robot; the executor keeps spinning the client
callbacks meanwhile. When it returns, a timer raises NodeFinished(0); on an exception, the error is logged
and NodeFinished(1).
"""

from __future__ import annotations

import re
import threading
import traceback
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from cassl.experiment.algorithm import Algorithm1
from cassl.experiment.methods import check_methods
from cassl.experiment.objects import object_splits
from cassl.experiment.plan import PlannedTrial, experiment_plan
from cassl.experiment.profile import load_profile
from cassl.experiment.study import Study
from cassl.launch.launcher import RESPAWNS
from cassl.orchestrator.bags import done_by_session, done_trials
from cassl.orchestrator.executor import GraphExecutor, wait_until_up
from cassl.orchestrator.progress import ProgressLines
from cassl.orchestrator.respawns import RespawnLog
from cassl.orchestrator.robot_client import JUDGES, Timeouts
from cassl.orchestrator.robots import RobotPool
from cassl.orchestrator.trial import TrialResult
from cassl.orchestrator.view import TrialView
from cassl_base.codes import TRIALS_TOPIC, Phase
from cassl_base.errors import ConfigError, NodeFinished
from cassl_learner.checkpoints import CheckpointError, load_checkpoint
from cassl_msgs.msg import GraspTrial

TASKS = ("experiment", "collect", "evaluate", "study")
NAMESPACE = re.compile(r"^(/[A-Za-z][A-Za-z0-9_]*)*$")


class OrchestratorNode(Node):
    """Drives the experiment; its process exits when the experiment is done (0) or failed (1)."""

    single_threaded = True  # callbacks only store messages and complete futures; the worker threads wait

    def __init__(self, **kwargs) -> None:
        super().__init__("orchestrator", **kwargs)
        p = self.declare_parameter
        self.run_dir = Path(str(p("run_dir", ".").value)).resolve()
        self.profile = load_profile(str(p("profile", "quick").value))
        self.bag_dir = self.run_dir / str(p("bag_dir", "bags").value)
        self.current_bag = str(p("current_bag", "").value)
        self.task = str(p("task", "experiment").value)
        self.checkpoint = Path(str(p("checkpoint", "").value)).resolve()
        if self.task not in TASKS:
            raise ConfigError(f"orchestrator: task must be one of {', '.join(TASKS)}, not '{self.task}'")
        if self.task == "evaluate":
            try:
                self.eval_stage = load_checkpoint(self.checkpoint).stage
            except CheckpointError as exc:
                raise ConfigError(f"orchestrator: {exc}") from None
        if self.task == "study":
            try:
                self.study_methods = check_methods([str(m) for m in p("study_methods", ["cassl"]).value])
            except ValueError as exc:
                raise ConfigError(f"orchestrator: {exc}") from None
            self.study_seeds = tuple(int(s) for s in p("study_seeds", [0]).value)
            if self.profile.study is None:
                raise ConfigError(f"orchestrator: profile {self.profile.name} has no study section")
        defaults = Timeouts()
        timeouts = Timeouts(**{k: float(p(f"timeout_{k}", v).value) for k, v in vars(defaults).items()})
        self.startup_timeout = float(p("startup_timeout", 120.0).value)
        if min(vars(timeouts).values()) <= 0 or self.startup_timeout <= 0:
            raise ConfigError("orchestrator: timeout_* and startup_timeout must be > 0")
        judge = str(p("judge", "scene").value)
        if judge not in JUDGES:
            raise ConfigError(f"orchestrator: judge must be one of {', '.join(JUDGES)}, got {judge!r}")
        robots = [str(v) for v in p("robots", [""]).value]
        if not robots or len(set(robots)) != len(robots) or not all(NAMESPACE.match(ns) for ns in robots):
            raise ConfigError(f"orchestrator: robots must be distinct namespaces ('' or /name...), got {robots}")
        publisher = self.create_publisher(GraspTrial, TRIALS_TOPIC,
                                          QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        lock = threading.Lock()
        view = TrialView(self, self.profile.view) if self.profile.view != "none" else None

        def publish(msg: GraspTrial, result: TrialResult) -> None:
            with lock:
                publisher.publish(msg)
                if view is not None:
                    view.show(msg, result)

        respawns = RespawnLog(self.run_dir / RESPAWNS)
        self.robots = [GraphExecutor(self, self.profile, self.run_dir.name, timeouts, publish, ns,
                                     respawns, self.startup_timeout, judge) for ns in robots]
        self.code: int | None = None
        self.create_timer(0.2, self._check_finished)
        self.worker = threading.Thread(target=self._work, name="algorithm1", daemon=True)
        self.worker.start()

    def _say(self, text: str) -> None:
        self.get_logger().info(text)

    def _check_finished(self) -> None:
        if self.code is not None:
            raise NodeFinished(self.code)

    def _wait_for_graph(self) -> None:
        def missing() -> list[str]:
            return list(dict.fromkeys(name for e in self.robots for name, up in e.ready().items() if not up))

        wait_until_up(missing, self.startup_timeout, f"the graph is not up after {self.startup_timeout:g} s")

    def _plan(self) -> list[PlannedTrial]:
        if self.task == "experiment":
            return experiment_plan(self.profile, object_splits)
        if self.task == "collect":
            return [t for t in experiment_plan(self.profile, object_splits) if t.phase == Phase.SENSITIVITY]
        return [t for t in experiment_plan(self.profile, object_splits, eval_stages=(self.eval_stage,))
                if t.phase == Phase.EVALUATION]

    def _work(self) -> None:
        try:
            self._wait_for_graph()
            if self.task == "study":
                self._study()
                self.code = 0
                return
            plan = self._plan()
            done = done_trials(self.bag_dir, self.run_dir.name, self.current_bag)
            self._say(f"profile {self.profile.name}, task {self.task}: {len(plan)} planned trials, {len(done)} "
                      f"already in the bags of {self.run_dir}")
            progress = ProgressLines(self._say, done, len(plan))
            algorithm = Algorithm1(self.profile, plan, self.run_dir, RobotPool(self.robots), done, progress)
            if self.task == "collect":
                batch = algorithm.collect_batch()
                self._say(f"collect done: {len(batch)} trials, success {sum(r.success for r in batch)}")
            else:
                results = (algorithm.run() if self.task == "experiment" else
                           algorithm.evaluate({self.eval_stage: self.checkpoint}))
                summary = ", ".join(f"{model} {name} {entry['success_rate']:.0%}" for model, sets in results.items()
                                    for name, entry in sets.items())
                self._say(f"{self.task} done: evaluation {summary}")
            self.code = 0
        except Exception:
            self.get_logger().error(f"{self.task} failed:\n{traceback.format_exc()}")
            self.code = 1

    def _study(self) -> None:
        study = Study(self.profile, self.study_methods, self.study_seeds, self.run_dir, RobotPool(self.robots),
                      done_by_session(self.bag_dir, self.current_bag), lambda *a: None, object_splits)
        counted = _Counted(study.done)
        study.progress = ProgressLines(self._say, counted, study.planned)
        self._say(f"profile {self.profile.name}, study of {', '.join(self.study_methods)} over seeds "
                  f"{', '.join(map(str, self.study_seeds))}: {study.planned} planned trials, {len(counted)} already in "
                  f"the bags of {self.run_dir}")
        study.run()
        self._say("study done")


class _Counted:
    """The trials done in all sessions, as one count (for the progress lines)."""

    def __init__(self, sessions: dict[str, dict]) -> None:
        self.sessions = sessions

    def __len__(self) -> int:
        return sum(len(d) for d in self.sessions.values())
