"""The in-process engine: `cassl collect --profile smoke --engine local` with a worker killed (SIGKILL) mid-collect
records every trial once, the same trials as an undisturbed run on one worker (`cassl bag diff`)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from cassl.bag.diff import diff_trials  # noqa: E402
from cassl.bag.trials import trial_messages  # noqa: E402
from cassl.orchestrator.bags import closed_bags  # noqa: E402

BATCH = 56  # the smoke profile's quasi-random trials
TIMEOUT = 300  # s a collect may take


def _collect(run_dir: Path, workers: int, log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cassl.cli", "collect", "--profile", "smoke", "--engine", "local",
                             "--workers", str(workers), "--run-dir", str(run_dir)], stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


def _workers(pid: int) -> list[int]:
    """The pool's worker processes under `pid` (not multiprocessing's resource tracker)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid and "spawn_main" in cmdline:
            out.append(int(entry.name))
    return out


def _ids(run_dir: Path) -> Counter:
    return Counter(msg.trial_id for msg, _ in trial_messages(closed_bags(run_dir / "bags")))


def test_a_worker_killed_mid_collect_has_its_trials_run_again_each_recorded_once(tmp_path):
    killed_dir, log = tmp_path / "killed", tmp_path / "killed.log"
    process = _collect(killed_dir, 2, log)
    deadline, killed = time.monotonic() + TIMEOUT, None
    while time.monotonic() < deadline and process.poll() is None and killed is None:
        if re.search(r"sensitivity: ([5-9]|\d\d)/56 trials", log.read_text()) and (workers := _workers(process.pid)):
            killed = workers[0]
            os.kill(killed, signal.SIGKILL)
        time.sleep(0.05)
    assert process.wait(TIMEOUT) == 0, log.read_text()[-3000:]
    text = log.read_text()
    assert killed is not None and "a worker died: running its" in text, text[-3000:]
    ids = _ids(killed_dir)
    assert len(ids) == BATCH and set(ids.values()) == {1}

    calm_dir = tmp_path / "calm"
    assert _collect(calm_dir, 1, tmp_path / "calm.log").wait(TIMEOUT) == 0, (tmp_path / "calm.log").read_text()
    assert diff_trials(closed_bags(killed_dir / "bags"), closed_bags(calm_dir / "bags")) == []
