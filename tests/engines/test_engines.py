"""The engines without the graph, against one undisturbed in-process `cassl collect --profile smoke` on one worker:
the in-process engine with a worker killed (SIGKILL) mid-collect records every trial once, the same trials; the
Ray engine on a head of its own (127.0.0.1, two CPUs) records the same trials and stops its head
(`cassl bag diff`)."""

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


def _collect(run_dir: Path, workers: int, log: Path, engine: str = "local") -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cassl.cli", "collect", "--profile", "smoke", "--engine", engine,
                             "--workers", str(workers), "--run-dir", str(run_dir)], stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


@pytest.fixture(scope="module")
def calm(tmp_path_factory) -> Path:
    """The smoke batch on one undisturbed in-process worker: its run folder."""
    root = tmp_path_factory.mktemp("calm")
    log = root / "calm.log"
    assert _collect(root / "calm", 1, log).wait(TIMEOUT) == 0, log.read_text()[-3000:]
    return root / "calm"


def _processes(word: str) -> set[int]:
    """The pids whose command line holds `word`."""
    found = set()
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and word in (entry / "cmdline").read_bytes().decode(errors="replace"):
                found.add(int(entry.name))
        except OSError:
            continue
    return found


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


def test_a_worker_killed_mid_collect_has_its_trials_run_again_each_recorded_once(calm, tmp_path):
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
    assert diff_trials(closed_bags(killed_dir / "bags"), closed_bags(calm / "bags")) == []


def test_the_ray_engine_on_a_head_of_its_own_records_the_same_trials_and_stops_it(calm, tmp_path):
    pytest.importorskip("ray")
    heads = _processes("gcs_server")
    log = tmp_path / "ray.log"
    assert _collect(tmp_path / "ray", 2, log, engine="ray").wait(TIMEOUT) == 0, log.read_text()[-3000:]
    assert "2 Ray workers" in log.read_text()
    ids = _ids(tmp_path / "ray")
    assert len(ids) == BATCH and set(ids.values()) == {1}
    assert diff_trials(closed_bags(tmp_path / "ray" / "bags"), closed_bags(calm / "bags")) == []
    deadline = time.monotonic() + 30
    while _processes("gcs_server") - heads and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not _processes("gcs_server") - heads  # the head it started is gone
