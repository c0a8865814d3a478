"""Trials that do not depend on the machine's load: the same run quiet and beside busy loops, compared trial by
trial (`cassl bag diff`); prints JSON: each run's wall time, the trials compared and every field that differs.

    python benchmarks/under_load.py --out-dir DIR [--profile smoke] [--task run] [--busy 0]

DIR/quiet and DIR/loaded are the two run folders (made afresh). `--busy` is the number of busy-loop processes
beside the loaded run (default: one per core). `--task collect` compares only the profile's quasi-random batch.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from cassl.bag.diff import diff_trials, trials_by_id
from cassl.orchestrator.bags import closed_bags


def spin(stop) -> None:
    """A busy loop until `stop` is set."""
    while not stop.is_set():
        sum(i * i for i in range(10_000))


def run(task: str, profile: str, run_dir: Path) -> tuple[int, float]:
    """`cassl TASK --profile P --run-dir D` from scratch; its exit code and wall seconds."""
    shutil.rmtree(run_dir, ignore_errors=True)
    start = time.monotonic()
    with (run_dir.parent / f"{run_dir.name}.log").open("w") as log:
        code = subprocess.run([sys.executable, "-m", "cassl.cli", task, "--profile", profile, "--run-dir",
                               str(run_dir)], stdout=log, stderr=subprocess.STDOUT).returncode
    return code, time.monotonic() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, required=True)
    parser.add_argument("--profile", default="smoke")
    parser.add_argument("--task", choices=("run", "collect"), default="run")
    parser.add_argument("--busy", type=int, default=0, help="busy-loop processes (0: one per core)")
    args = parser.parse_args()
    args.out_dir.mkdir(parents=True, exist_ok=True)
    busy = args.busy or os.cpu_count() or 1
    quiet_code, quiet_s = run(args.task, args.profile, args.out_dir / "quiet")
    stop = multiprocessing.Event()
    loops = [multiprocessing.Process(target=spin, args=(stop,), daemon=True) for _ in range(busy)]
    for p in loops:
        p.start()
    try:
        loaded_code, loaded_s = run(args.task, args.profile, args.out_dir / "loaded")
    finally:
        stop.set()
        for p in loops:
            p.join()
    a, b = closed_bags(args.out_dir / "quiet" / "bags"), closed_bags(args.out_dir / "loaded" / "bags")
    differences = diff_trials(a, b)
    print(json.dumps({"profile": args.profile, "task": args.task, "busy_processes": busy, "cores": os.cpu_count(),
                      "quiet": {"exit": quiet_code, "wall_s": round(quiet_s, 1), "trials": len(trials_by_id(a))},
                      "loaded": {"exit": loaded_code, "wall_s": round(loaded_s, 1), "trials": len(trials_by_id(b))},
                      "differences": differences, "agree": not differences and quiet_code == loaded_code == 0},
                     indent=1))


if __name__ == "__main__":
    main()
