"""End-to-end throughput of the CASSL graph, printed as JSON.

Runs `cassl run --profile P` in a fresh run folder through the full multi-process graph (recorder, sim_world,
perception, planner, policy_server, orchestrator), stops it (SIGINT, a clean stop) once --trials trial records
are in (0: the whole profile), then reads the trial records back from its bag. Reports trials per minute while
collecting (the pauses where a stage's model trains are left out) and overall, the outcomes, the mean wall
time of each step of a trial from the GraspTrial timings (perception, policy, planning, execution = the arm and
gripper actions of sim_world, other = scene resets, IK, the judge and messaging; with several robots these
overlap, so they no longer add up to the pace) and each node process's CPU seconds per trial (from /proc),
by process and by kind of node, and in all. With --robots 1,2,4 it measures each number of robots in turn
(`cassl run --robots N`, a fresh run folder each) and prints the speed-up over the first with the cores'
busy share beside it. Targets (one robot, 2-core machine): >= 120 trials per minute (goal 150), < 0.8
CPU-seconds per trial in all (goal).
Usage: python benchmarks/graph.py [--profile quick] [--trials 300] [--robots 1,2,4] [--run-dir DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from cassl.orchestrator.bags import closed_bags
from cassl.report.run_folder import Trial, read_trials
from cassl.report.summary import outcome_name
from cassl_base.codes import Outcome

STARTED = re.compile(r"\[launch\] started (\w+) \((\w+)\), pid (\d+)")
DONE = re.compile(r"\((\d+)/(\d+) in all\)")
STEPS = ("perception", "policy", "planning", "execution")  # GraspTrial.<step>_time; the rest is "other"
TARGET = 120.0  # trials per minute, one robot
CPU_GOAL = 0.8  # CPU-seconds per trial in all


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far [s]."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_graph(profile: str, run_dir: Path, trials: int, timeout: float,
              robots: int) -> tuple[dict[str, float], dict[str, str], int, float]:
    """Run the experiment until `trials` records (0: to its end); returns (CPU s per node over the measured
    window, each node's kind, trials done in the window, window wall seconds). The window starts at the
    first trial record."""
    log = run_dir / "benchmark.log"
    process = subprocess.Popen([sys.executable, "-m", "cassl.cli", "run", "--profile", profile,
                                "--run-dir", str(run_dir), "--robots", str(robots)], stdout=log.open("w"),
                               stderr=subprocess.STDOUT, start_new_session=True)
    pids: dict[str, int] = {}
    kinds: dict[str, str] = {}
    start: tuple[float, dict[str, float], int] | None = None
    done, deadline = 0, time.monotonic() + timeout
    try:
        while process.poll() is None and time.monotonic() < deadline:
            text = log.read_text()
            started = STARTED.findall(text)
            pids.update({name: int(pid) for name, _, pid in started})
            kinds.update({name: kind for name, kind, _ in started})
            counts = DONE.findall(text)
            done = int(counts[-1][0]) if counts else 0
            if done >= 1 and start is None:
                start = (time.monotonic(), {n: cpu_seconds(p) for n, p in pids.items()}, done)
            if trials and done >= trials:
                break
            time.sleep(0.2)
        if start is None:
            raise SystemExit(f"no trial finished; see {log}")
        cpu = {n: cpu_seconds(p) - start[1][n] for n, p in pids.items()}
        wall = time.monotonic() - start[0]
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            process.wait(60)
    return cpu, kinds, done - start[2], wall


def summarise(trials: list[Trial], cpu: dict[str, float], kinds: dict[str, str], window_trials: int,
              window_s: float) -> dict:
    trials = sorted(trials, key=lambda t: t.recorded)
    times = np.array([t.recorded for t in trials])
    gaps = np.diff(times)
    same_step = np.array([(a.phase, a.stage) == (b.phase, b.stage) for a, b in zip(trials[:-1], trials[1:])])
    collecting = float(gaps[same_step].sum()) if len(gaps) else 0.0
    mean = {k: float(np.mean([t.times[k] for t in trials])) for k in (*STEPS, "total")}
    steps = {k: mean[k] for k in STEPS}
    steps["other"] = max(0.0, mean["total"] - sum(steps.values()))
    outcomes = Counter(outcome_name(t.outcome) for t in trials)
    per_trial_cpu = {n: c / max(window_trials, 1) for n, c in cpu.items()}
    by_kind = Counter()
    for n, c in per_trial_cpu.items():
        by_kind[kinds.get(n, n)] += c
    rate = 60.0 * int(same_step.sum()) / collecting if collecting > 0 else 0.0
    return {
        "trials": len(trials),
        "trials_per_min": round(rate, 1),
        "trials_per_min_overall": round(60.0 * (len(trials) - 1) / float(times[-1] - times[0]), 1)
        if len(trials) > 1 else 0.0,
        "robots": len({t.robot for t in trials}),
        "success_rate": round(sum(t.outcome == Outcome.SUCCESS for t in trials) / len(trials), 3),
        "outcomes": dict(outcomes.most_common()),
        "mean_trial_s": round(mean["total"], 3),
        "step_s": {k: round(v, 3) for k, v in steps.items()},
        "step_share": {k: round(v / mean["total"], 3) for k, v in steps.items()},
        "cpu_s_per_trial": {n: round(c, 3) for n, c in per_trial_cpu.items()},
        "cpu_s_per_trial_by_node": {n: round(c, 3) for n, c in by_kind.items()},
        "cpu_s_per_trial_total": round(sum(per_trial_cpu.values()), 3),
        "cpu_share": {n: round(c / max(sum(cpu.values()), 1e-9), 3) for n, c in cpu.items()},
        "cpu_busy_of_all_cores": round(sum(cpu.values()) / window_s / (os.cpu_count() or 1), 3),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="quick")
    parser.add_argument("--trials", type=int, default=300, help="stop after this many trials (0: the whole profile)")
    parser.add_argument("--robots", default="1", help="numbers of robots to measure, in turn (e.g. 1,2,4)")
    parser.add_argument("--run-dir", type=Path, help="parent of the run folders (default: a fresh temporary one)")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds before a run is stopped anyway")
    args = parser.parse_args()
    counts = [int(n) for n in args.robots.split(",")]
    runs: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="cassl-graph-") as tmp:
        for n in counts:
            run_dir = ((args.run_dir or Path(tmp)) / f"{args.profile}-robots{n}").resolve()
            run_dir.mkdir(parents=True, exist_ok=True)
            cpu, kinds, window_trials, window_s = run_graph(args.profile, run_dir, args.trials, args.timeout, n)
            runs[str(n)] = summarise(read_trials(closed_bags(run_dir / "bags")), cpu, kinds, window_trials, window_s)
    first = runs[str(counts[0])]
    out = {"benchmark": "graph", "profile": args.profile, "machine": platform.machine(), "cpus": os.cpu_count(),
           "target_trials_per_min_one_robot": TARGET, "cpu_goal_s_per_trial": CPU_GOAL, "runs": runs,
           f"speedup_over_{counts[0]}": {n: round(r["trials_per_min"] / max(first["trials_per_min"], 1e-9), 2)
                                         for n, r in runs.items()},
           "cpu_busy_of_all_cores": {n: r["cpu_busy_of_all_cores"] for n, r in runs.items()}}
    if "1" in runs:
        out["meets_target_one_robot"] = runs["1"]["trials_per_min"] >= TARGET
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
