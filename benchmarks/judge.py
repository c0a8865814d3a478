"""The judge without a simulator (cassl_base.judge) against the sim's truth, on the same grasps: quasi-random
trials of the one trial (benchmarks/grasps.py over cassl/Grasp-v0) of every catalogue split's objects in turn, and
for each grasp that reached the lift both verdicts: the `sensed` judge's from what a real robot senses (the
fingers the hand's status calls stopped on something; the head camera's depth on the object's place, the
detection box's pixels standing above the table, before the grasp and after the lift: the orchestrator's
SensedJudge) and the `scene` judge's, the truth (the object rose by half the lift: what the trial records).
Prints JSON: the confusion matrix, the agreement with its Wilson 95% interval and the disagreeing trials.

Usage: python benchmarks/judge.py [--trials 300] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from grasps import quasi_random  # noqa: E402

from cassl.experiment.objects import object_splits  # noqa: E402
from cassl.orchestrator import answers  # noqa: E402
from cassl.report.stats import wilson_interval  # noqa: E402
from cassl_sim.gym_env import GraspEnv  # noqa: E402
from cassl_sim.robot import SimRobot  # noqa: E402


class BothJudges:
    """The in-process robot answering the trial's judge with the scene's truth, the sensed verdict kept beside it."""

    def __init__(self, robot: SimRobot) -> None:
        self.robot, self.verdict = robot, None

    def __getattr__(self, name: str):
        return getattr(self.robot, name)

    def held(self, placed, seen) -> tuple[bool, str]:
        truth, detail = self.robot.held(placed, seen)
        depth_after = self.robot.frame()[1]
        with self.robot.lock:
            status = self.robot.hand.status()
        sensed = answers.sensed(status, seen, depth_after, self.robot.camera())
        self.verdict = {"judge": sensed.success, "detail": sensed.detail, "truth": truth,
                        "camera_decided": sensed.fingers >= 1 and not sensed.success}
        return truth, detail


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=300, help="grasps attempted")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    splits = object_splits()
    ids = [i for split in ("train", "set_a", "set_b", "set_c") for i in splits[split]]
    env = GraspEnv(split="train", use_egl=True)
    robot = env.robot = BothJudges(env.robot)
    counts = {"judged": 0, "not_lifted": 0, "no_detection": 0}
    verdicts: list[dict] = []
    t0 = time.perf_counter()
    for grasp in quasi_random(env, args.trials, ids[::max(1, len(ids) // args.trials)], args.seed):
        if grasp.outcome == "no_detection":
            counts["no_detection"] += 1
        elif robot.verdict is None:  # decided before the lift
            counts["not_lifted"] += 1
        else:
            counts["judged"] += 1
            verdicts.append({"trial": grasp.index, "object": grasp.object_id, **robot.verdict})
        robot.verdict = None
    renderer = "egl" if robot.world.egl else "tiny"
    env.close()
    out = {"trial": "the one trial (cassl/Grasp-v0)", "trials": args.trials, "seed": args.seed, **counts,
           "goal": 0.98, "camera_decided": sum(v["camera_decided"] for v in verdicts),
           "against_truth": _agreement(verdicts), "renderer": renderer, "wall_s": round(time.perf_counter() - t0, 1)}
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())
    os._exit(0)  # it built planners (cassl_sim.gym_env)


def _agreement(verdicts: list[dict]) -> dict:
    """Confusion matrix, agreement with its Wilson 95% interval, and the disagreeing trials."""
    confusion = {"true_success": 0, "false_success": 0, "false_failure": 0, "true_failure": 0}
    for v in verdicts:
        confusion[("true_" if v["judge"] == v["truth"] else "false_") + ("success" if v["judge"] else "failure")] += 1
    agree, n = confusion["true_success"] + confusion["true_failure"], len(verdicts)
    return {"confusion": confusion, "agreement": agree / n if n else None,
            "wilson95": list(wilson_interval(agree, n)) if n else None,
            "disagreements": [{k: v[k] for k in ("trial", "object", "judge", "detail")}
                              for v in verdicts if v["judge"] != v["truth"]]}


if __name__ == "__main__":
    main()
