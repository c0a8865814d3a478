"""The in-process engine: Algorithm 1's TrialExecutor over worker processes, one per core, each with a simulated
robot of its own (cassl_sim.robot: world, perception, planner and policy in one process, no DDS), the graph's
node parameters its settings. This process writes every record into the run's one rosbag2 bag, flushed as it
comes (what the offline tools, the report and resume read: /cassl/trials), so a kill loses none and the same
command resumes. A worker that dies (killed, out of memory) has its trials run again by a new pool, none
recorded twice; an error outside a trial (a bug) stops the step with its traceback.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from rclpy.serialization import deserialize_message

from cassl.bag.writer import BagWriter
from cassl.engines import worker
from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_base.codes import TRIALS_TOPIC
from cassl_learner.datasets import TrialRecord, record_from_message
from cassl_msgs.msg import GraspTrial

ROBOTS = {"sim_world": "cassl_sim.robot:SimRobot"}  # the in-process robot of a graph's robot node
POOL_RESTARTS = 3  # new pools a step may start after workers died, before it gives up


class TrialBag:
    """The run's bag of trial records, each flushed to disk as it is written."""

    def __init__(self, path: Path) -> None:
        self.writer = BagWriter(path)
        self.writer.add_topic(TRIALS_TOPIC, "cassl_msgs/msg/GraspTrial")

    @property
    def path(self) -> Path:
        return self.writer.path

    def record(self, data: bytes) -> TrialRecord:
        """Write one serialized GraspTrial, flushed; its record."""
        self.writer.write(TRIALS_TOPIC, time.time_ns(), data)
        self.writer.flush()
        return record_from_message(deserialize_message(data, GraspTrial))

    def close(self) -> None:
        self.writer.close()


class LocalEngine:
    """Runs a step's trials on `workers` processes at once; each record is written to `bag` as it comes back."""

    def __init__(self, target: str, parameters: Mapping[str, dict], workers: int, bag: TrialBag,
                 say: Callable[[str], None] = print) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.target, self.parameters, self.workers, self.bag, self.say = target, dict(parameters), workers, bag, say
        self.session = ""
        self.checkpoint: Path | None = None
        self.pool = self._pool()

    def _pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=worker.start, initargs=(self.target, self.parameters))

    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        self.checkpoint = Path(checkpoint).resolve()

    def run_trials(self, trials: Sequence[PlannedTrial],
                   sampling: Callable[[PlannedTrial], Sampling]) -> Iterator[TrialRecord]:
        todo = {t.trial_id: t for t in trials}
        restarts = 0
        while todo:
            futures = {self._submit(t, sampling(t)): t.trial_id for t in todo.values()}
            try:
                for future in as_completed(futures):  # one waiter a future (wait() would add one a call)
                    data, error = future.result()
                    record = self.bag.record(data)
                    del todo[futures[future]]
                    if error:
                        self.say(f"trial {record.trial_id}: {error}")
                    yield record
            except BrokenProcessPool:
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise RuntimeError(f"in-process workers died {restarts} times in one step; "
                                       f"{len(todo)} trials not run") from None
                self.say(f"a worker died: running its {len(todo)} unrecorded trials again on new workers")
                self.pool.shutdown(wait=False, cancel_futures=True)
                self.pool = self._pool()
            finally:
                for future in futures:
                    future.cancel()

    def _submit(self, trial: PlannedTrial, sampling: Sampling) -> Future:
        return self.pool.submit(worker.run, trial, sampling, self.checkpoint, self.session)

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)
