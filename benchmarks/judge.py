"""The judge without a simulator (cassl_base.judge) against the sim's truth: quasi-random grasps of every
catalogue object in the sim (ROS-free, the sim's own fast trial), and for each one that reached the lift the
judge's verdict from what a real robot senses (the fingers sim_world's hand status calls stopped on something,
Gripper.stopped_on_something; the head camera's depth on the object's mask before and after) against two
truths: the graph's (the object rose by half the lift when it looks) and the sim's own trial's (a finger
still touches the object and it is off the table by half the lift; it differs on objects slipping out as
the judge looks). Each grasp is judged twice: with perception's own mask of the object, and with the mask
the orchestrator's `sensed` judge uses (the detection box's pixels standing above the table,
cassl_base.judge.object_mask). Prints JSON: per mask, the confusion matrix, the agreement with its Wilson
95% interval and the disagreeing trials against each truth.

Usage: python benchmarks/judge.py [--trials 300] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from cassl.perception.pipeline import Perception  # noqa: E402
from cassl.report.stats import wilson_interval  # noqa: E402
from cassl_base.camera import Camera  # noqa: E402
from cassl_base.judge import judge, moved_share, object_mask  # noqa: E402
from cassl_base.motion import LIFT_HEIGHT  # noqa: E402
from cassl_sim import calibration, objects, trial  # noqa: E402
from cassl_sim.world import SimWorld  # noqa: E402

BACKGROUND_FRAMES = 5


def _perception(world: SimWorld, rng: np.random.Generator) -> Perception:
    """Perception with the empty table learned, as the graph's perception node learns it."""
    i = world.intrinsics
    position, rotation = world.camera_pose()
    perception = Perception(Camera(i.fx, i.fy, i.cx, i.cy, position, rotation), BACKGROUND_FRAMES)
    world.clear_objects()
    world.reset_robot()
    for _ in range(BACKGROUND_FRAMES):
        frame = world.render(rng=rng)
        perception.learn(frame.rgb, frame.depth)
    return perception


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=300, help="grasps attempted")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    world = SimWorld(seed=args.seed)
    rng = np.random.default_rng(args.seed)
    ids = [i for split in objects.splits().values() for i in split]
    counts = {"judged": 0, "not_lifted": 0, "no_detection": 0}
    verdicts: list[dict] = []  # with perception's mask
    box_verdicts: list[dict] = []  # with the orchestrator's (the box above the table)
    t0 = time.perf_counter()
    try:
        perception = _perception(world, rng)
        for k, c in enumerate(calibration.sobol_controls(args.trials, args.seed)):
            world.clear_objects()
            world.reset_robot()
            object_id = ids[k % len(ids)]
            placed = world.place(objects.get(object_id))
            z0 = world.object_pose(placed)[0][2]
            before = world.render(rng=rng)
            detections = perception.process(before.rgb, before.depth)
            if not detections:
                counts["no_detection"] += 1
                continue
            detection = max(detections, key=lambda d: d.mask_area)
            box_mask = object_mask(before.depth, detection.bbox, perception.camera, detection.table_height)
            result = calibration.controls_trial(world, placed, c, rng)
            if result.outcome not in (trial.SUCCESS, trial.SLIPPED):  # the graph decides these before the lift
                counts["not_lifted"] += 1
                continue
            after = world.render(rng=rng)
            fingers = len(world.gripper.stopped_on_something())
            rise = float(world.object_pose(placed)[0][2] - z0)
            counts["judged"] += 1
            for mask, kept in ((detection.mask, verdicts), (box_mask, box_verdicts)):
                verdict = judge(fingers, moved_share(mask, before.depth, after.depth))
                kept.append({"trial": k, "object": object_id, "judge": verdict.success, "detail": verdict.detail,
                             "camera_decided": verdict.fingers >= 1 and not verdict.success,
                             "rise_m": round(rise, 4), "graph_truth": rise >= LIFT_HEIGHT / 2,
                             "sim_truth": result.success})
    finally:
        world.close()
    out = {"trials": args.trials, "seed": args.seed, **counts, "goal": 0.98,
           **{name: {"camera_decided": sum(v["camera_decided"] for v in kept),  # a finger on something, object stayed
                     "against_graph_truth": _agreement(kept, "graph_truth"),
                     "against_sim_truth": _agreement(kept, "sim_truth")}
              for name, kept in (("perception_mask", verdicts), ("box_mask", box_verdicts))},
           "renderer": "egl" if world.egl else "tiny", "wall_s": round(time.perf_counter() - t0, 1)}
    sys.stdout.flush()
    os.dup2(_STDOUT, 1)
    print(json.dumps(out, indent=2))


def _agreement(verdicts: list[dict], truth: str) -> dict:
    """Confusion matrix, agreement with its Wilson 95% interval, and the disagreeing trials."""
    confusion = {"true_success": 0, "false_success": 0, "false_failure": 0, "true_failure": 0}
    for v in verdicts:
        confusion[("true_" if v["judge"] == v[truth] else "false_") + ("success" if v["judge"] else "failure")] += 1
    agree, n = confusion["true_success"] + confusion["true_failure"], len(verdicts)
    return {"confusion": confusion, "agreement": agree / n if n else None,
            "wilson95": list(wilson_interval(agree, n)) if n else None,
            "disagreements": [{k: v[k] for k in ("trial", "object", "judge", "detail", "rise_m")}
                              for v in verdicts if v["judge"] != v[truth]]}


if __name__ == "__main__":
    main()
