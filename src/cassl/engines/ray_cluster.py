"""The Ray engine: Algorithm 1's TrialExecutor over a Ray cluster, for users who outgrow one machine. Each trial is
a Ray task of one CPU on any node's worker process, which builds its simulated robot on its first task and keeps
it (engines/worker.py); the stage's model travels through the object store as its file's bytes. This process
writes every record into the run's one bag as it comes back, as the in-process engine does. A task whose worker
died is run again by Ray (up to RETRIES times), and is recorded once, when its answer comes; an error outside a
trial stops the step with its traceback.

Without an address, a head of this process's own is started on 127.0.0.1 (no dashboard) with one CPU per
worker, and stopped at the end.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path

from cassl.engines import worker
from cassl.engines.local import TrialBag
from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl_learner.datasets import TrialRecord

RETRIES = 3  # runs of a task whose worker died, after the first


class RayEngine:
    """Runs a step's trials as Ray tasks on the cluster at `address` (None: a local head of `workers` CPUs)."""

    def __init__(self, address: str | None, target: str, parameters: Mapping[str, dict], workers: int,
                 bag: TrialBag, say: Callable[[str], None] = print) -> None:
        import ray
        self.ray = ray
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, _node_ip_address="127.0.0.1", include_dashboard=False, log_to_driver=False)
        self.task = ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=False)(worker.run_anywhere)
        self.target, self.parameters, self.bag, self.say = target, dict(parameters), bag, say
        self.session, self.model = "", None

    def use_session(self, session: str) -> None:
        self.session = session

    def use_model(self, checkpoint: Path) -> None:
        checkpoint = Path(checkpoint)
        self.model = self.ray.put((checkpoint.name, checkpoint.read_bytes()))

    def run_trials(self, trials: Sequence[PlannedTrial],
                   sampling: Callable[[PlannedTrial], Sampling]) -> Iterator[TrialRecord]:
        pending = [self.task.remote(self.target, self.parameters, t, sampling(t), self.model, self.session)
                   for t in trials]
        try:
            while pending:
                done, pending = self.ray.wait(pending, num_returns=1)
                data, error = self.ray.get(done[0])
                record = self.bag.record(data)
                if error:
                    self.say(f"trial {record.trial_id}: {error}")
                yield record
        finally:
            for ref in pending:
                self.ray.cancel(ref, force=True)

    def close(self) -> None:
        self.ray.shutdown()
