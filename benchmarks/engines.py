"""The graph against the in-process engine, printed as JSON: the same quick-batch design rows, then greedy
evaluation trials of one checkpoint, through the graph on two robots and through the in-process engine on two
workers, one after the other in one run.

For each engine and kind: `cassl collect --profile quick` (the batch) or `cassl evaluate CHECKPOINT --profile
ablation` (its 360 novel-object placements, greedy), stopped with SIGINT once --trials records are in. The pace
is the trials a minute between the first record and the last measured one (the progress lines), the CPU the
user + system seconds of every process under the command over that window (/proc), per trial. The checkpoint is
M0 trained with the quick profile's settings on the in-process batch run's records (`cassl train`), the same for
both engines. Outcomes: the trials both engines ran, compared field by field (`cassl bag diff`). Targets (2-core
machine, nothing else running): the in-process engine at least 1.5x the graph's trials a minute (goal 3x) at no
more than 0.35 CPU-s a batch trial (goal 0.2), the same outcomes.
Usage: python benchmarks/engines.py [--trials 300] [--out benchmarks/engines.json] [--work DIR]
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
from pathlib import Path

from cassl.bag.diff import trials_by_id
from cassl.orchestrator.bags import closed_bags

DONE = re.compile(r"\((\d+)/(\d+) in all\)")
SPEEDUP, SPEEDUP_GOAL, CPU_TARGET, CPU_GOAL = 1.5, 3.0, 0.35, 0.2
TICK = os.sysconf("SC_CLK_TCK")


def tree_cpu(root: int) -> float:
    """User + system CPU seconds of `root` and every live process under it (children reaped: theirs too)."""
    parents, cpu = {}, {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry.name)] = int(fields[1])
            cpu[int(entry.name)] = sum(int(f) for f in fields[11:15]) / TICK

    def under(pid: int) -> bool:
        while pid > 1:
            if pid == root:
                return True
            pid = parents.get(pid, 0)
        return False
    return sum(c for pid, c in cpu.items() if under(pid))


def measure(command: list[str], log: Path, trials: int, timeout: float = 1800, env: dict | None = None) -> dict:
    """Run the command (in `env`, default this one's) until `trials` records are in; its pace and CPU per trial
    between the first and the last."""
    process = subprocess.Popen(command, stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True,
                               env=env)
    first = last = None
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        done = [int(m.group(1)) for m in DONE.finditer(log.read_text())]
        n = max(done, default=0)
        if n >= 1 and first is None:
            first = (n, time.monotonic(), tree_cpu(process.pid))
        if n >= trials:
            last = (n, time.monotonic(), tree_cpu(process.pid))
            break
        time.sleep(0.05)
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
    process.wait(120)
    if first is None or last is None:
        raise RuntimeError(f"{' '.join(command)} stopped before {trials} trials:\n{log.read_text()[-3000:]}")
    n, seconds, cpu = last[0] - first[0], last[1] - first[1], last[2] - first[2]
    return {"trials": n, "trials_per_min": round(60 * n / seconds, 1), "cpu_s_per_trial": round(cpu / n, 3)}


def compared(a: Path, b: Path) -> dict:
    left, right = trials_by_id(closed_bags(a / "bags")), trials_by_id(closed_bags(b / "bags"))
    common = sorted(left.keys() & right.keys())
    differ = [t for t in common if left[t] != right[t]]
    return {"compared": len(common), "differ": len(differ), "differing_trials": differ[:20]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/engines.json"))
    parser.add_argument("--work", type=Path, help="where the run folders go (default: a temporary folder)")
    args = parser.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="engines-"))
    work.mkdir(parents=True, exist_ok=True)
    cassl = [sys.executable, "-m", "cassl.cli"]
    engines = {"graph": ["--engine", "graph", "--robots", "2"], "local": ["--engine", "local", "--workers", "2"]}
    result: dict = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine()},
                    "trials": args.trials, "batch": {}, "greedy": {}}
    for name, options in engines.items():
        result["batch"][name] = measure([*cassl, "collect", "--profile", "quick", "--run-dir",
                                         str(work / f"batch-{name}"), *options], work / f"batch-{name}.log",
                                        args.trials)
    checkpoint = work / "m0.pt"
    subprocess.run([*cassl, "train", *map(str, closed_bags(work / "batch-local" / "bags")), "--out", str(checkpoint),
                    "--input-size", "64", "--epochs", "10"], check=True, stdout=subprocess.DEVNULL)
    for name, options in engines.items():
        result["greedy"][name] = measure([*cassl, "evaluate", str(checkpoint), "--profile", "ablation", "--run-dir",
                                          str(work / f"greedy-{name}"), *options], work / f"greedy-{name}.log",
                                         args.trials)
    for kind in ("batch", "greedy"):
        runs = result[kind]
        runs["speedup"] = round(runs["local"]["trials_per_min"] / runs["graph"]["trials_per_min"], 2)
        runs["outcomes"] = compared(work / f"{kind}-graph", work / f"{kind}-local")
    result["targets"] = {"speedup": SPEEDUP, "speedup_goal": SPEEDUP_GOAL, "cpu_s_per_batch_trial": CPU_TARGET,
                         "cpu_goal": CPU_GOAL,
                         "met": all(result[k]["speedup"] >= SPEEDUP for k in ("batch", "greedy"))
                         and result["batch"]["local"]["cpu_s_per_trial"] <= CPU_TARGET
                         and all(result[k]["outcomes"]["differ"] == 0 for k in ("batch", "greedy"))}
    text = json.dumps(result, indent=1)
    args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
