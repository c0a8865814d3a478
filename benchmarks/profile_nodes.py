"""Where each node's CPU goes: py-spy samples every node of a `cassl collect` graph for a while, printed as JSON
(per node: active samples, CPU seconds they stand for, the functions with the most samples of their own, and
chosen functions with everything they call).

    python benchmarks/profile_nodes.py --run-dir DIR [--profile quick] [--seconds 40] [--py-spy PATH]

py-spy (see benchmarks/collect_spy.py) samples Python threads only (a native thread of Fast DDS is not seen;
native code called from Python counts for the calling frame), at 100 Hz, from the tenth trial on. DIR is
created; the collect is stopped after.
"""
from __future__ import annotations

import argparse
import json
import re
from collections import Counter
from pathlib import Path

from collect_spy import spy_on_collect

NODES = ("sim_world", "perception", "orchestrator", "planner", "recorder", "policy_server")
WATCHED = ("SimWorld.step", "SharedWorld.run_sim_calls", "HeadCamera.render", "HeadCamera.publish",
           "SimWorldNode._publish_joints", "Executor.wait_for_ready_callbacks", "Perception.process",
           "PerceptionNode._pair", "ArmIK.solve", "ArmPlanner.plan", "ThreadedBagWriter._run",
           "PolicyCore.answer", "run_grasp_trial")


def frame_name(frame: str) -> str:
    """'func (path/file.py:12)' -> 'func (file.py)'."""
    return re.sub(r" \((?:.*/)?([^/]+):\d+\)", r" (\1)", frame)


def summary(raw: Path, rate: int) -> dict:
    """Samples, their CPU seconds, the top self-time functions and the WATCHED functions' inclusive shares."""
    total, own, inclusive = 0, Counter(), Counter()
    for line in raw.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        names = [frame_name(f) for f in stack.split(";")]
        total += int(count)
        own[names[-1]] += int(count)
        for name in set(names):
            inclusive[name.split(" (")[0]] += int(count)
    share = lambda n: round(n / total, 3) if total else 0.0  # noqa: E731
    return {"samples": total, "cpu_s": round(total / rate, 1),
            "self": {name: share(n) for name, n in own.most_common(8)},
            "inclusive": {name: share(inclusive[name]) for name in WATCHED if inclusive[name]}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True)
    parser.add_argument("--profile", default="quick")
    parser.add_argument("--seconds", type=int, default=40)
    parser.add_argument("--py-spy", default="py-spy", help="the py-spy executable")
    args = parser.parse_args()
    spied, _, _ = spy_on_collect(args.run_dir, args.profile, 1, args.seconds, args.py_spy,
                                 lambda started: [name for name in NODES if name in started])
    print(json.dumps({"profile": args.profile, "seconds": args.seconds, "rate_hz": 100,
                      "nodes": {name: summary(args.run_dir / f"{name}.txt", 100) for name in spied}}, indent=1))


if __name__ == "__main__":
    main()
