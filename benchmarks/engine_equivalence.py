"""Are the graph's and the in-process engine's success rates the same? An equivalence test on paired trials,
printed as JSON.

    python benchmarks/engine_equivalence.py --work DIR [--trials 2000] [--margin 0.03] [--local RUN_DIR]

The same design rows, objects and seeds (the `ablation_batch_10k` profile's quasi-random batch, its first
--trials trials) through the graph on two robots and through the in-process engine on two workers (or the
in-process run folder given with --local), each stopped once --trials records are in. On the trials both ran:
how many differ in any field (`cassl bag diff`), the success of each with its Wilson interval, the discordant
pairs, and two one-sided exact tests that the rates differ by less than --margin (`paired_equivalence`: both p <
0.05 shows them the same). With about 30% of pairs discordant, fewer than 2,000 trials cannot show a 3-point
margin; between these engines far fewer pairs are discordant.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

from engines import measure

from cassl.bag.diff import trials_by_id
from cassl.orchestrator.bags import closed_bags
from cassl.report.stats import paired_equivalence, rate_with_interval

PROFILE = "ablation_batch_10k"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True, help="where the run folders go")
    parser.add_argument("--trials", type=int, default=2000)
    parser.add_argument("--margin", type=float, default=0.03, help="the equivalence margin, a rate (default 0.03)")
    parser.add_argument("--local", type=Path, help="an in-process run folder of the profile to use instead")
    args = parser.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    cassl = [sys.executable, "-m", "cassl.cli", "collect", "--profile", PROFILE]
    pace = {}
    runs = {"graph": args.work / "graph", "local": args.local or args.work / "local"}
    for name, options in (("graph", ["--engine", "graph", "--robots", "2"]),
                          ("local", ["--engine", "local", "--workers", "2"])):
        if name == "local" and args.local:
            continue
        pace[name] = measure([*cassl, "--run-dir", str(runs[name]), *options], args.work / f"{name}.log",
                             args.trials)
    graph, local = (trials_by_id(closed_bags(runs[n] / "bags")) for n in ("graph", "local"))
    common = sorted(graph.keys() & local.keys())[:args.trials]
    differ = [t for t in common if graph[t] != local[t]]
    won = {n: [int(bool(t[i]["success"])) for i in common] for n, t in (("graph", graph), ("local", local))}
    graph_only = sum(g and not w for g, w in zip(won["graph"], won["local"]))
    local_only = sum(w and not g for g, w in zip(won["graph"], won["local"]))
    out = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine()},
           "profile": PROFILE, "trials": len(common), "pace": pace, "differ": len(differ),
           "differing_trials": differ[:50],
           "success": {n: rate_with_interval(sum(v), len(v)) for n, v in won.items()},
           "equivalence": paired_equivalence(graph_only, local_only, len(common), args.margin)}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
