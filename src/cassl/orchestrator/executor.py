"""GraphExecutor: Algorithm 1's TrialExecutor for one robot of the graph.

Each planned trial runs as cassl.orchestrator.trial.run_grasp_trial over the robot's RobotClient; its result
becomes one GraspTrial, published on /cassl/trials whatever the outcome. A trial during which a node of the
graph was respawned is run again once the graph is back (a trial depends on its plan entry alone, so the
re-run is the trial the crash interrupted).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from rclpy.node import Node

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.profile import Profile
from cassl.experiment.steps import Sampling
from cassl.orchestrator import records
from cassl.orchestrator.calls import Caller
from cassl.orchestrator.failures import NodeTimeout
from cassl.orchestrator.respawns import RespawnLog
from cassl.orchestrator.robot_client import RobotClient, Timeouts
from cassl.orchestrator.trial import run_grasp_trial
from cassl_base.judge import JudgeConfig
from cassl_learner.datasets import TrialRecord, record_from_message


def wait_until_up(missing: Callable[[], list[str]], timeout: float, what: str) -> None:
    """Poll until missing() names nothing; RuntimeError `what`, naming what is still missing, after `timeout` s."""
    deadline = time.monotonic() + timeout
    while gone := missing():
        if time.monotonic() > deadline:
            raise RuntimeError(f"{what}: no {', '.join(gone)}")
        time.sleep(0.1)


class GraphExecutor:
    """Runs planned trials on one robot of the graph (its nodes under `namespace`) and publishes their
    records with `publish` (GraspTrial, TrialResult -> None); call from one worker thread."""

    def __init__(self, node: Node, profile: Profile, session: str, timeouts: Timeouts, publish,
                 namespace: str = "", respawns: RespawnLog | None = None,
                 startup_timeout: float = 120.0, judge: str = "scene",
                 judge_config: JudgeConfig = JudgeConfig()) -> None:
        self.session, self.robot, self.publish = session, namespace, publish
        self.respawns, self.startup_timeout = respawns, startup_timeout
        self.seen = respawns.count() if respawns else 0  # respawn-log lines already dealt with
        self.checkpoint: Path | None = None  # the policy's current model, loaded again after a respawn
        self.log = node.get_logger()
        calls = Caller(profile.trial_timeout_s, profile.retries, lambda: bool(self._crashed()))
        self.client = RobotClient(node, namespace, timeouts.capped(profile.trial_timeout_s), calls,
                                  judge, judge_config)

    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        self.checkpoint = Path(checkpoint)
        while True:
            try:
                return self.client.load_policy(checkpoint)
            except NodeTimeout:
                if not self._crashed():
                    raise
                self._wait_until_back()

    def ready(self) -> dict[str, bool]:
        """Whether each service, action and stream this robot's trials use is up, by name."""
        return self.client.ready()

    def run_trial(self, trial: PlannedTrial, sampling: Sampling) -> TrialRecord:
        """Run and publish the trial; one during which a node was respawned is run again once the graph is
        back."""
        while True:
            result = run_grasp_trial(self.client, trial, sampling)
            crashed = self._crashed()
            if not crashed:
                if result.error:
                    self.log.error(f"trial {trial.trial_id}: {result.error}")
                msg = records.trial_message(trial, sampling, result, self.session, self.robot, self.client.clock())
                self.publish(msg, result)
                return record_from_message(msg)
            self.log.warning(f"trial {trial.trial_id}{' on ' + self.robot if self.robot else ''}: "
                             f"{', '.join(crashed)} restarted during it; running it again when the graph is back")
            self._wait_until_back()
            if self.checkpoint is not None:
                self.use_model(self.checkpoint)

    def _crashed(self) -> list[str]:
        """The nodes respawned since the last recovery."""
        return self.respawns.since(self.seen) if self.respawns else []

    def _wait_until_back(self) -> None:
        """After a respawn: forget the streams of before, wait for every server and current streams, learn the
        background again on the next trial."""
        self.seen = self.respawns.count()
        self.client.forget()
        wait_until_up(lambda: [name for name, up in {**self.ready(), **self.client.streams_current()}.items()
                               if not up],
                      self.startup_timeout, f"the graph is not back {self.startup_timeout:g} s after a respawn")

