"""The graph's pace at two versions of the code, printed as JSON: is it any slower?

    python benchmarks/graph_versions.py BEFORE AFTER [--trials 300] [--rounds 2] [--out FILE] [--work DIR]

BEFORE and AFTER are source trees (e.g. `git worktree add --detach /tmp/before COMMIT`). Each round runs, for
each tree in turn, `cassl collect --profile quick --robots 2` through the node graph with that tree first on the
Python path (the same environment and built interfaces otherwise), stopped once --trials records are in; the pace
and the CPU per trial as benchmarks/engines.py measures them, and the records of the two trees compared field by
field (`cassl bag diff`). Rounds alternate the trees, so a drift of the machine falls on both. Run it with nothing
else running.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from engines import compared, measure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", type=Path, nargs=2, help="the source trees before and after")
    parser.add_argument("--trials", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--out", type=Path, help="also write the JSON here")
    parser.add_argument("--work", type=Path, help="where the run folders go (default: a temporary folder)")
    args = parser.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix="graph-versions-"))
    work.mkdir(parents=True, exist_ok=True)
    runs: dict[str, list[dict]] = {"before": [], "after": []}
    for k in range(args.rounds):
        for name, tree in zip(runs, args.trees):
            head = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True,
                                  text=True).stdout.strip()
            env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree / "src"), str(tree)]),
                   "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
            folder = work / f"{name}-{k}"
            command = [sys.executable, "-m", "cassl.cli", "collect", "--profile", "quick", "--robots", "2",
                       "--run-dir", str(folder)]
            runs[name].append({"commit": head, **measure(command, work / f"{name}-{k}.log", args.trials, env=env)})
    summary = {name: {"commit": r[0]["commit"],
                      "trials_per_min": round(statistics.mean(x["trials_per_min"] for x in r), 1),
                      "cpu_s_per_trial": round(statistics.mean(x["cpu_s_per_trial"] for x in r), 3), "rounds": r}
               for name, r in runs.items()}
    out = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine()},
           "trials": args.trials, **summary,
           "after_over_before": round(summary["after"]["trials_per_min"] / summary["before"]["trials_per_min"], 3),
           "outcomes": compared(work / "before-0", work / "after-0")}
    text = json.dumps(out, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
