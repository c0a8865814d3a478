"""Fault injection: SIGKILL the nodes of a running `cassl run` / `cassl study` every few trials.

Watches the command's output (a log file): the launcher's "started NAME (node), pid P" lines name each
node's current process, the orchestrator's "(N/M in all)" lines count the trials done. Every `every` trials
the next node of `victims` (cycled) is killed with SIGKILL, its whole process group. Used by
tests/orchestrator/test_run.py and benchmarks/faults.py.
"""

from __future__ import annotations

import os
import re
import signal
import threading
import time
from collections.abc import Sequence
from pathlib import Path

STARTED = re.compile(r"\[launch\] started (\w+) \(\w+\), pid (\d+)")
DONE = re.compile(r"\((\d+)/\d+ in all\)")


class FaultInjector:
    """Kills victims[k % len(victims)] when the run has done (k + 1) * every trials, for k < kills."""

    def __init__(self, log: Path, victims: Sequence[str], every: int, kills: int) -> None:
        self.log, self.victims, self.every, self.kills = log, list(victims), every, kills
        self.killed: list[tuple[str, int, int]] = []  # (node, pid, trials done then)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="faults", daemon=True)

    def __enter__(self) -> FaultInjector:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    def _watch(self) -> None:
        while not self._stop.is_set() and len(self.killed) < self.kills:
            text = self.log.read_text(errors="replace") if self.log.exists() else ""
            pids = {m.group(1): int(m.group(2)) for m in STARTED.finditer(text)}
            counts = DONE.findall(text)
            done = int(counts[-1]) if counts else 0
            victim = self.victims[len(self.killed) % len(self.victims)]
            if done >= (len(self.killed) + 1) * self.every and victim in pids:
                try:
                    os.killpg(pids[victim], signal.SIGKILL)
                except ProcessLookupError:
                    pass
                else:
                    self.killed.append((victim, pids[victim], done))
                    self._wait_restarted(victim, pids[victim])
            self._stop.wait(0.2)

    def _wait_restarted(self, victim: str, pid: int) -> None:
        """Until the victim runs again (a new pid), so that the next kill finds a live node."""
        deadline = time.monotonic() + 120
        while not self._stop.is_set() and time.monotonic() < deadline:
            text = self.log.read_text(errors="replace")
            pids = {m.group(1): int(m.group(2)) for m in STARTED.finditer(text)}
            if pids.get(victim, pid) != pid:
                return
            self._stop.wait(0.2)
