"""Where a trial's wall time goes: py-spy samples the orchestrator's trial thread and the sim's simulation thread,
idle time included, during a `cassl collect`; printed as JSON.

Each sample of the orchestrator's trial thread is put under the step of `_trial` (cassl.orchestrator.trial) it
was in, named by that step's source line (`robot.move(approach, ...)`), with the innermost function it waited in;
each sample of sim_world's simulation thread under what that thread did (a physics step, a render, publishing,
a placement, the paused wait). Shares are of all the thread's samples; seconds a trial are the shares times the
mean wall time of a trial over the window.

    python benchmarks/trial_timeline.py --run-dir DIR [--profile quick] [--robots 1] [--seconds 40] [--py-spy PATH]

py-spy: see benchmarks/collect_spy.py. Sampling starts at the tenth trial; DIR is created; the collect is stopped after.
"""
from __future__ import annotations

import argparse
import json
import re
from collections import Counter
from pathlib import Path

from collect_spy import spy_on_collect

FRAME = re.compile(r"^(?P<func>[\w.<>]+) \((?P<path>[^:]+):(?P<line>\d+)\)$")
TRIAL_FILE = "cassl/orchestrator/trial.py"
SIM_STEPS = (("SharedWorld.run_sim_calls", "scene command (placement and its settling)"),
             ("SimWorld.step", "physics step"), ("HeadCamera.render", "render a frame"),
             ("HeadCamera.publish", "publish a frame"), ("SimWorldNode._publish_joints", "publish joint states"),
             ("SharedWorld.check_watches", "goal conditions"), ("Event.wait", "paused: waiting for work"))


def frames(line: str) -> tuple[str, list[str]]:
    """A py-spy raw line -> (thread name, its frames outermost first); the count is dropped."""
    stack = line.rpartition(" ")[0].split(";")
    return stack[0], stack[1:]


def trial_steps(raw: Path, source: list[str]) -> tuple[Counter, Counter, int]:
    """Samples of the thread running `_trial`: by step (its source line) and by (step, innermost function)."""
    samples = [(line.rpartition(" ")[2], frames(line)) for line in raw.read_text().splitlines() if line]
    threads = Counter(thread for _, (thread, stack) in samples
                      if any(f.startswith("_trial (") and TRIAL_FILE in f for f in stack))
    if not threads:
        raise SystemExit(f"no sample of the trial thread in {raw}")
    worker = threads.most_common(1)[0][0]
    by_step, by_wait, total = Counter(), Counter(), 0
    for count, (thread, stack) in samples:
        if thread != worker:
            continue
        total += int(count)
        inner = stack[-1].split(" (")[0] if stack else "?"
        step = "outside a trial (between trials, the robot's queue)"
        for f in stack:
            m = FRAME.match(f)
            if m and m["func"] == "_trial" and m["path"].endswith(TRIAL_FILE):
                step = source[int(m["line"]) - 1].strip()
        by_step[step] += int(count)
        by_wait[(step, inner)] += int(count)
    return by_step, by_wait, total


def sim_thread(raw: Path) -> tuple[Counter, int]:
    """Samples of sim_world's simulation thread (the one in `SimWorldNode._loop`) by what it does."""
    by_what, total = Counter(), 0
    for line in raw.read_text().splitlines():
        if not line:
            continue
        _, stack = frames(line)
        names = [f.split(" (")[0] for f in stack]
        if "SimWorldNode._loop" not in names:
            continue
        count = int(line.rpartition(" ")[2])
        total += count
        what = next((label for func, label in SIM_STEPS if func in names), "the loop itself (schedules, locks)")
        by_what[what] += count
    return by_what, total


def orchestrator_and_first_sim(started: list[str]) -> list[str]:
    return ["orchestrator", next(name for name in started if name.startswith("sim_world"))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run-dir", type=Path, required=True)
    parser.add_argument("--profile", default="quick")
    parser.add_argument("--robots", type=int, default=1)
    parser.add_argument("--seconds", type=int, default=40)
    parser.add_argument("--py-spy", default="py-spy", help="the py-spy executable")
    args = parser.parse_args()
    spied, trials, wall = spy_on_collect(args.run_dir, args.profile, args.robots, args.seconds, args.py_spy,
                                         orchestrator_and_first_sim, ("--idle", "--threads", "--full-filenames"))
    source = (Path(__file__).resolve().parents[1] / "src" / TRIAL_FILE).read_text().splitlines()
    by_step, by_wait, total = trial_steps(args.run_dir / "orchestrator.txt", source)
    sim, sim_total = sim_thread(args.run_dir / f"{spied[1]}.txt")
    per_trial = wall / trials * args.robots  # one trial thread's wall time a trial
    share = lambda n, of: round(n / of, 3)  # noqa: E731
    steps = {step: {"share": share(n, total), "s_per_trial": round(per_trial * n / total, 4),
                    "waiting_in": {inner: share(m, n) for (s, inner), m in by_wait.most_common() if s == step
                                   and m / n >= 0.05}}
             for step, n in by_step.most_common()}
    print(json.dumps({"profile": args.profile, "robots": args.robots, "seconds": args.seconds, "rate_hz": 100,
                      "trials": trials, "wall_s_per_trial": round(per_trial, 4), "trial_thread_samples": total,
                      "trial_steps": steps,
                      "sim_thread": {what: {"share": share(n, sim_total),
                                            "s_per_trial": round(per_trial * n / sim_total, 4)}
                                     for what, n in sim.most_common()}}, indent=1))


if __name__ == "__main__":
    main()
