"""Soak: the graph for a few thousand trials; each node's memory (RSS) and CPU over time, printed as JSON.

Runs `cassl collect` with a profile whose quasi-random batch has --trials trials (a copy of --profile with
sobol_n raised), samples every node's RSS and CPU time from /proc every --every seconds, and reads the
trials done from the orchestrator's progress lines. Prints per node the RSS at the start and the end, the
slope of RSS per 1,000 trials (least squares over the samples after the first tenth: start-up excluded),
the CPU seconds per trial, and the trial rate in the first and the last tenth of the run.
Goal: no node grows more than 20 MB per 1,000 trials, and the rate does not fall.

Usage: python benchmarks/soak.py --run-dir DIR [--trials 3000] [--robots 1] [--profile quick]
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from cassl.experiment.profile import PROFILE_DIR
from cassl.launch.faults import DONE, STARTED
from cassl.ros_env import claim_domain_id, ros_environment

PAGE = 4096
TICKS = 100  # os.sysconf("SC_CLK_TCK") on Linux


def sample(pid: int) -> tuple[float, float] | None:
    """(RSS in MB, CPU seconds) of a process, None when it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        rss = int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * PAGE / 1e6
    except (FileNotFoundError, ProcessLookupError):
        return None
    return rss, (int(stat[11]) + int(stat[12])) / TICKS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True)
    parser.add_argument("--trials", type=int, default=3000)
    parser.add_argument("--robots", type=int, default=1)
    parser.add_argument("--profile", default="quick")
    parser.add_argument("--every", type=float, default=10.0, help="seconds between samples")
    args = parser.parse_args()
    args.run_dir.mkdir(parents=True, exist_ok=True)
    profile = yaml.safe_load((PROFILE_DIR / f"{args.profile}.yaml").read_text())
    profile["name"] = f"soak-{args.profile}"
    profile["sensitivity"]["sobol_n"] = math.ceil(args.trials / 14)
    profile_path = args.run_dir / "soak_profile.yaml"
    profile_path.write_text(yaml.safe_dump(profile))
    log = args.run_dir / "soak.log"
    domain, lock = claim_domain_id()
    command = [sys.executable, "-m", "cassl.cli", "collect", "--profile", str(profile_path), "--run-dir",
               str(args.run_dir / "run"), "--robots", str(args.robots), "--domain-id", str(domain)]
    samples: list[dict] = []
    start = time.monotonic()
    try:
        process = subprocess.Popen(command, env=ros_environment(domain, "LOCALHOST", args.run_dir / "ros_logs"),
                                   stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True)
        while process.poll() is None:
            time.sleep(args.every)
            text = log.read_text(errors="replace")
            pids = {m.group(1): int(m.group(2)) for m in STARTED.finditer(text)}
            done = DONE.findall(text)
            nodes = {name: s for name, pid in pids.items() if (s := sample(pid)) is not None}
            samples.append({"t": time.monotonic() - start, "trials": int(done[-1]) if done else 0, "nodes": nodes})
        code = process.wait()
    finally:
        lock.close()
    print(json.dumps({"command": " ".join(command), "exit_code": code, **summarise(samples)}, indent=2))


def summarise(samples: list[dict]) -> dict:
    total = samples[-1]["trials"] if samples else 0
    steady = [s for s in samples if s["trials"] >= total / 10]
    nodes = sorted({n for s in samples for n in s["nodes"]})
    out: dict = {"trials": total, "minutes": round(samples[-1]["t"] / 60, 1) if samples else 0, "nodes": {}}
    for name in nodes:
        points = [(s["trials"], *s["nodes"][name]) for s in steady if name in s["nodes"]]
        if len(points) < 3:
            continue
        trials, rss, cpu = (np.array(v, dtype=float) for v in zip(*points))
        slope = float(np.polyfit(trials, rss, 1)[0]) * 1000 if np.ptp(trials) else float("nan")
        out["nodes"][name] = {"rss_mb_first": round(rss[0], 1), "rss_mb_last": round(rss[-1], 1),
                              "rss_mb_per_1000_trials": round(slope, 2),
                              "cpu_s_per_trial": round(float((cpu[-1] - cpu[0]) / max(np.ptp(trials), 1)), 3)}
    for label, lo, hi in (("rate_first_tenth", 0, total / 10), ("rate_last_tenth", total * 0.9, total)):
        window = [s for s in samples if lo <= s["trials"] <= hi]
        if len(window) >= 2 and window[-1]["t"] > window[0]["t"]:
            trials, seconds = window[-1]["trials"] - window[0]["trials"], window[-1]["t"] - window[0]["t"]
            out[label] = round(60 * trials / seconds, 1)
    return out


if __name__ == "__main__":
    main()
