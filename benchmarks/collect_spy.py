"""py-spy on nodes of a running `cassl collect`, the part the graph's profiling benchmarks share.

py-spy is not a dependency of the project: install it anywhere (`pip install py-spy`) and give its path.
"""
from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

STARTED = re.compile(r"started (\w+) \(\w+\), pid (\d+)")
DONE = re.compile(r": (\d+)/\d+ trials")


def spy_on_collect(run_dir: Path, profile: str, robots: int, seconds: int, py_spy: str,
                   choose: Callable[[list[str]], list[str]],
                   flags: tuple[str, ...] = ()) -> tuple[list[str], int, float]:
    """Run `cassl collect` into RUN_DIR/run (its log RUN_DIR/collect.log); from its tenth trial on, py-spy records
    the nodes `choose` picks from the started ones, at 100 Hz for `seconds`, raw, into RUN_DIR/NODE.txt; then the
    collect is stopped. Returns the nodes recorded, the trials done meanwhile and the wall seconds it took."""
    run_dir.mkdir(parents=True, exist_ok=True)
    log = run_dir / "collect.log"
    collect = subprocess.Popen([sys.executable, "-m", "cassl.cli", "collect", "--profile", profile, "--robots",
                                str(robots), "--run-dir", str(run_dir / "run")], stdout=log.open("w"),
                               stderr=subprocess.STDOUT, start_new_session=True)
    done = lambda: max((int(n) for n in DONE.findall(log.read_text())), default=0)  # noqa: E731
    try:
        while done() < 10:
            if collect.poll() is not None:
                raise SystemExit(f"the collect ended early: {log}")
            time.sleep(0.5)
        pids = {name: int(pid) for name, pid in STARTED.findall(log.read_text())}
        names = choose(list(pids))
        first, t0 = done(), time.monotonic()
        spies = [subprocess.Popen([py_spy, "record", *flags, "--nonblocking", "-r", "100", "-d", str(seconds), "-f",
                                   "raw", "-o", str(run_dir / f"{name}.txt"), "-p", str(pids[name])],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for name in names]
        for spy in spies:
            spy.wait()
        return names, done() - first, time.monotonic() - t0
    finally:
        collect.send_signal(signal.SIGINT)
        collect.wait(60)
