"""RobotPool: Algorithm 1's TrialExecutor over the graph's robots: each planned trial goes to whichever robot
is free, and its record comes back as soon as it is published.

What a trial does depends on its plan entry alone (seed, object, pose, controls): the sim is reset and the
object placed from the trial's seed, the planner is seeded with it, and the stage's model is the one policy
server's, which all robots share. One worker thread per robot and step; a step ends when all its trials did.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator.executor import GraphExecutor
from cassl_learner.datasets import TrialRecord


class RobotPool:
    """Runs a step's trials on every robot at once, in plan order as robots become free."""

    def __init__(self, robots: Sequence[GraphExecutor]) -> None:
        if not robots:
            raise ValueError("a robot pool needs at least one robot")
        self.robots = list(robots)

    def use_session(self, session: str) -> None:
        for robot in self.robots:
            robot.use_session(session)

    def use_model(self, checkpoint: Path) -> None:
        self.robots[0].use_model(checkpoint)  # the policy server is shared
        for robot in self.robots[1:]:
            robot.checkpoint = Path(checkpoint)  # each loads it again after a respawn

    def run_trials(self, trials: Sequence[PlannedTrial],
                   sampling: Callable[[PlannedTrial], Sampling]) -> Iterator[TrialRecord]:
        todo: queue.SimpleQueue[PlannedTrial] = queue.SimpleQueue()
        for trial in trials:
            todo.put(trial)
        done: queue.SimpleQueue[TrialRecord | BaseException] = queue.SimpleQueue()
        stop = threading.Event()

        def work(robot: GraphExecutor) -> None:
            while not stop.is_set():
                try:
                    trial = todo.get_nowait()
                except queue.Empty:
                    return
                try:
                    done.put(robot.run_trial(trial, sampling(trial)))
                except BaseException as exc:  # a bug, not a failed trial (those are records): the step stops
                    done.put(exc)
                    return

        workers = [threading.Thread(target=work, args=(robot,), name=f"trials{robot.robot or '/'}", daemon=True)
                   for robot in self.robots[:max(1, len(trials))]]
        for worker in workers:
            worker.start()
        try:
            for _ in trials:
                item = done.get()
                if isinstance(item, BaseException):
                    raise item
                yield item
        finally:
            stop.set()
            for worker in workers:
                worker.join()
