"""Can theta relative to the object decide a grasp in this simulation? A paired sweep in physics, printed as JSON.

    python benchmarks/theta_sweep.py [--placements 6] [--others 3] [--thetas 16] [--seed 0] [--min-elongation 1.3]

The learner's theta should follow an elongated object only if the physics rewards it. No learner is involved:
each novel object (Sets B and C) is placed on the table as the evaluation places it (random tilt, falling to a
stable rest; cassl/Grasp-v0's seeded placement), its resting footprint's long axis and elongation (square root of
the ratio of the second moments of its hull points in x, y: the sim's truth, for grouping) are measured, and
objects at least `--min-elongation` long are swept. For each placement and each setting of the other five
controls, the same grasp of the one trial at the detection box's centre is tried with `--thetas` closing
directions evenly spaced around the long axis (the object placed again with the same seed, so in the same resting
pose, before each trial). The other controls are, in turn, the ablation batch's modal greedy vector (MODAL_BINS,
paper_batch's M0) and `--others` quasi-random (Sobol) vectors per placement.

Reported: success by the axial angle between the closing direction and the long axis (0: along, 90: across), per
elongation class, with Wilson intervals; within each sweep, across (67.5-90 degrees) against along (0-22.5), paired
by (placement, other controls), exact McNemar; and how many sweeps succeed at some theta but not at all (where
choosing theta from the image could pay). Each sweep's outcomes are listed as one letter per direction (s success,
m missed, l slipped, c collision, u unreachable, p plan failed, n not detected, e error), the k-th at 360 k /
thetas degrees from the long axis.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np
from scipy.stats import binomtest

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from grasps import sobol_controls  # noqa: E402

from cassl.report.stats import rate_with_interval  # noqa: E402
from cassl_learner.controls import bins_to_values  # noqa: E402
from cassl_sim import objects  # noqa: E402
from cassl_sim.gym_env import GraspEnv, NotDetected  # noqa: E402
from cassl_sim.world import SimWorld  # noqa: E402

MODAL_BINS = (9, 4, 5, 2, 0, 12)  # docs/results/ablation: paper_batch seed 0's modal greedy vector
ELONGATION_CLASSES = ((1.3, 1.6), (1.6, math.inf))
LETTERS = {"success": "s", "missed": "m", "slipped": "l", "collision": "c", "unreachable": "u", "plan_failed": "p",
           "no_detection": "n", "error": "e"}
ALONG, ACROSS = 22.5, 67.5  # degrees: axial distance at most ALONG is along, at least ACROSS across


def footprint(world: SimWorld, placed) -> tuple[float, float, np.ndarray]:
    """(long-axis angle in base_link [rad], elongation, footprint centre (x, y)) of a resting object."""
    pos, orn = world.object_pose(placed)
    rot = np.array(world.pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    xy = (objects.vertices(placed.spec) @ rot.T + np.asarray(pos))[:, :2]
    lo, hi = xy.min(0), xy.max(0)
    values, vectors = np.linalg.eigh(np.cov((xy - xy.mean(0)).T))
    axis = vectors[:, 1]
    return math.atan2(axis[1], axis[0]), math.sqrt(values[1] / max(values[0], 1e-12)), (lo + hi) / 2


def axial_distance_deg(closing: float, axis: float) -> float:
    """Angle between two undirected lines [degrees, 0..90]."""
    d = math.degrees(closing - axis) % 180.0
    return min(d, 180.0 - d)


def place(env: GraspEnv, object_id: str, placement: int) -> dict | None:
    """The object placed with the placement's seed: the observation (None: not detected)."""
    try:
        return env.reset(seed=0, options={"object_id": object_id, "placement": placement})[0]
    except NotDetected:
        return None


def sweep(env: GraspEnv, object_id: str, placement: int, axis: float, others: np.ndarray, thetas: int) -> list[dict]:
    """One trial per closing direction around `axis`, the object placed again in the same resting pose before
    each, grasped at the detection box's centre."""
    out = []
    for k in range(thetas):
        closing = axis + 2 * math.pi * k / thetas
        theta = math.remainder(math.pi / 2 - closing, 2 * math.pi)  # closing yaw = pi/2 - theta (grasp_pose)
        obs = place(env, object_id, placement)
        if obs is None:
            outcome = "no_detection"
        else:
            x, y, w, h = obs["box"]
            action = {"patch": np.array([x + w / 2, y + h / 2], np.float32),
                      "controls": np.array([theta, *others], np.float32)}
            outcome = env.step(action)[4]["outcome"]
        out.append({"axial_deg": round(axial_distance_deg(closing, axis), 1), "outcome": outcome})
    return out


def compact(s: dict) -> dict:
    """A sweep as committed: its outcomes as one letter per closing direction (LETTERS), in sweep order."""
    return {**{k: v for k, v in s.items() if k != "trials"},
            "outcomes": "".join(LETTERS[t["outcome"]] for t in s["trials"])}


def summarise(sweeps: list[dict]) -> dict:
    by_class = []
    for lo, hi in ELONGATION_CLASSES:
        group = [s for s in sweeps if lo <= s["elongation"] < hi]
        trials = [t for s in group for t in s["trials"]]
        angles = sorted({t["axial_deg"] for t in trials})
        rows = [{"axial_deg": a, **rate_with_interval(sum(t["outcome"] == "success" for t in trials
                                                             if t["axial_deg"] == a),
                                                         sum(t["axial_deg"] == a for t in trials))}
                for a in angles]
        across_only = along_only = 0
        for s in group:  # paired: the same placement and other controls, one across and one along direction
            for t_across in (t for t in s["trials"] if t["axial_deg"] >= ACROSS):
                for t_along in (t for t in s["trials"] if t["axial_deg"] <= ALONG):
                    a, b = t_across["outcome"] == "success", t_along["outcome"] == "success"
                    across_only += a and not b
                    along_only += b and not a
        discordant = across_only + along_only
        some = sum(any(t["outcome"] == "success" for t in s["trials"]) for s in group)
        every = sum(all(t["outcome"] == "success" for t in s["trials"]) for s in group)
        by_class.append({
            "elongation": [lo, None if math.isinf(hi) else hi], "objects": len({s["object"] for s in group}),
            "sweeps": len(group), "by_axial_angle": rows,
            "across_vs_along_pairs": {"across_only": across_only, "along_only": along_only,
                                      "mcnemar_p": round(binomtest(across_only, discordant).pvalue, 6)
                                      if discordant else None},
            "sweeps_with_some_success": some, "sweeps_all_success": every,
            "sweeps_theta_decides": some - every})
    return {"classes": by_class}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--placements", type=int, default=6, help="placements per object (default 6)")
    parser.add_argument("--others", type=int, default=3, help="quasi-random other-control vectors per placement "
                        "(default 3)")
    parser.add_argument("--thetas", type=int, default=16, help="closing directions per sweep (default 16)")
    parser.add_argument("--seed", type=int, default=0, help="world and design seed (default 0)")
    parser.add_argument("--min-elongation", type=float, default=1.3, help="footprints swept (default 1.3)")
    args = parser.parse_args()
    t0 = time.perf_counter()
    env = GraspEnv(split="B", use_egl=False)
    modal = bins_to_values(np.array(MODAL_BINS))[1:]
    design = sobol_controls(64, args.seed)[:, 1:]
    rng = np.random.default_rng(args.seed)
    sweeps, measured, d = [], [], 0
    for object_id in objects.splits()["set_b"] + objects.splits()["set_c"]:
        for p in range(args.placements):
            placement = int(rng.integers(2 ** 31))
            if place(env, object_id, placement) is None:
                measured.append({"object": object_id, "placement": p, "detected": False})
                continue
            world = env.robot.world
            axis, elongation, _ = footprint(world, next(iter(world.objects.values())))
            measured.append({"object": object_id, "placement": p, "elongation": round(elongation, 3)})
            if elongation < args.min_elongation:
                continue
            vectors = [("modal", modal)]
            for _ in range(args.others):
                vectors.append(("sobol", design[d % len(design)]))
                d += 1
            for kind, others in vectors:
                sweeps.append({"object": object_id, "placement": p, "elongation": round(elongation, 3),
                               "others": kind, "controls": [round(float(v), 4) for v in others],
                               "trials": sweep(env, object_id, placement, axis, others, args.thetas)})
    env.close()
    out = {"trial": "the one trial (cassl/Grasp-v0)", "args": vars(args),
           "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
           "wall_s": round(time.perf_counter() - t0, 1), "placements_measured": measured,
           "modal_others": summarise([s for s in sweeps if s["others"] == "modal"]),
           "sobol_others": summarise([s for s in sweeps if s["others"] == "sobol"]),
           "sweeps": [compact(s) for s in sweeps]}
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(out, indent=1) + "\n").encode())
    os._exit(0)  # it built planners (cassl_sim.gym_env)


if __name__ == "__main__":
    main()
