"""`orchestrator`: runs (or resumes) Algorithm 1 through the graph, then finishes, which stops the graph.

Parameters (config/orchestrator.yaml): run_dir (the run folder; the session is its identity's, RUN_DIR/run.json,
written by the command before the launch or here when absent: identity.py), profile (name or
path), task (experiment: the whole of Algorithm 1; collect: only its quasi-random batch; evaluate: the
profile's evaluation sets with one checkpoint; study: cassl.experiment.study over study_methods and
study_seeds, sessions seed_S/UNIT), checkpoint (for evaluate), bag_dir (under run_dir),
current_bag (the bag the recorder of this launch writes, not read back), robots (the robots' namespaces:
[""] for the one robot of the root namespace, ["/robot_0", "/robot_1", ...] for several), timeout_* (seconds
per try of each call), startup_timeout and judge (scene: the sim's truth; sensed: what a
real robot senses, cassl_base.judge).
A worker thread waits for the graph, then runs the task (tasks.py: the trials already in the bags, the fixed
plan, Algorithm 1 or the study) with a RobotPool of one GraphExecutor per robot; the executor keeps spinning
the client callbacks meanwhile. When it returns, a timer raises NodeFinished(0); on an exception, the error is
logged and NodeFinished(1).
"""

from __future__ import annotations

import re
import threading
import traceback
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from cassl.experiment.profile import load_profile
from cassl.launch.launcher import RESPAWNS
from cassl.orchestrator.executor import GraphExecutor, wait_until_up
from cassl.orchestrator.respawns import RespawnLog
from cassl.orchestrator.robot_client import Timeouts
from cassl.orchestrator.robots import RobotPool
from cassl.orchestrator.tasks import Task
from cassl.orchestrator.trial import TrialResult
from cassl.orchestrator.view import TrialView
from cassl_base.codes import TRIALS_TOPIC
from cassl_base.errors import ConfigError, NodeFinished
from cassl_msgs.msg import GraspTrial

NAMESPACE = re.compile(r"^(/[A-Za-z][A-Za-z0-9_]*)*$")


class OrchestratorNode(Node):
    """Drives the experiment; its process exits when the experiment is done (0) or failed (1)."""

    single_threaded = True  # callbacks only store messages and complete futures; the worker threads wait

    def __init__(self, **kwargs) -> None:
        super().__init__("orchestrator", **kwargs)
        p = self.declare_parameter
        self.run_dir = Path(str(p("run_dir", ".").value)).resolve()
        self.profile = load_profile(str(p("profile", "quick").value))
        try:
            self.task = Task(str(p("task", "experiment").value), self.profile, self.run_dir,
                             self.run_dir / str(p("bag_dir", "bags").value), str(p("current_bag", "").value),
                             Path(str(p("checkpoint", "").value)).resolve(),
                             tuple(str(m) for m in p("study_methods", ["cassl"]).value),
                             tuple(int(s) for s in p("study_seeds", [0]).value))
            self.task.claim()
        except ConfigError as exc:
            raise ConfigError(f"orchestrator: {exc}") from None
        defaults = Timeouts()
        timeouts = Timeouts(**{k: float(p(f"timeout_{k}", v).value) for k, v in vars(defaults).items()})
        self.startup_timeout = float(p("startup_timeout", 120.0).value)
        if min(vars(timeouts).values()) <= 0 or self.startup_timeout <= 0:
            raise ConfigError("orchestrator: timeout_* and startup_timeout must be > 0")
        judge = str(p("judge", "scene").value)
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
        try:
            self.robots = [GraphExecutor(self, self.profile, self.task.session, timeouts, publish, ns,
                                         respawns, self.startup_timeout, judge) for ns in robots]
        except ValueError as exc:  # e.g. an unknown judge
            raise ConfigError(f"orchestrator: {exc}") from None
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

    def _work(self) -> None:
        try:
            self._wait_for_graph()
            self.task.run(RobotPool(self.robots), self._say)
            self.code = 0
        except Exception:
            self.get_logger().error(f"{self.task.name} failed:\n{traceback.format_exc()}")
            self.code = 1
