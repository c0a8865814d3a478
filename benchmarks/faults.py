"""Fault injection, longer than the suite's: `cassl run` (or `cassl study`) while a node of every kind is
SIGKILLed in turn every few trials; prints JSON: the kills, the exit code, the wall time, the trials in the
bags, and whether every planned trial is recorded exactly once.

Usage: python benchmarks/faults.py --run-dir DIR [--profile smoke] [--every 10] [--kills 12] [--robots 2]
       (DIR is created; run it again with a new DIR)
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from cassl.bag.trials import load_trials
from cassl.experiment.objects import object_splits
from cassl.experiment.plan import experiment_plan
from cassl.experiment.profile import load_profile
from cassl.launch.faults import FaultInjector
from cassl.orchestrator.bags import closed_bags
from cassl.ros_env import claim_domain_id, ros_environment

NODES = ("sim_world", "perception", "planner", "policy_server", "recorder", "orchestrator")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True)
    parser.add_argument("--profile", default="smoke")
    parser.add_argument("--every", type=int, default=10, help="trials between kills")
    parser.add_argument("--kills", type=int, default=12)
    parser.add_argument("--robots", type=int, default=1)
    args = parser.parse_args()
    victims = [n if n in ("policy_server", "recorder", "orchestrator") or args.robots == 1 else f"{n}_{i % args.robots}"
               for i, n in enumerate(NODES)]
    domain, lock = claim_domain_id()
    log = args.run_dir.with_suffix(".log")
    command = [sys.executable, "-m", "cassl.cli", "run", "--profile", args.profile, "--run-dir", str(args.run_dir),
               "--robots", str(args.robots), "--domain-id", str(domain)]
    start = time.monotonic()
    try:
        with FaultInjector(log, victims, args.every, args.kills) as faults:
            process = subprocess.Popen(command, env=ros_environment(domain, "LOCALHOST", args.run_dir / "ros_logs"),
                                       stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True)
            try:
                code = process.wait()
            except KeyboardInterrupt:
                os.killpg(process.pid, signal.SIGINT)
                code = process.wait()
    finally:
        lock.close()
    plan = experiment_plan(load_profile(args.profile), object_splits)
    records = load_trials(closed_bags(args.run_dir / "bags"))
    ids = Counter(r.trial_id for r in records if r.session == args.run_dir.name)
    print(json.dumps({
        "command": " ".join(command), "exit_code": code, "minutes": round((time.monotonic() - start) / 60, 1),
        "kills": [{"node": n, "pid": p, "trials_done": d} for n, p, d in faults.killed],
        "planned": len(plan), "recorded": sum(ids.values()),
        "recorded_twice": sorted(i for i, c in ids.items() if c > 1),
        "missing": sorted({t.trial_id for t in plan} - set(ids)), "log": str(log),
    }, indent=2))


if __name__ == "__main__":
    main()
