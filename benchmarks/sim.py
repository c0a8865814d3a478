"""Sim benchmark: the one trial's time in one process (cassl/Grasp-v0: reset, placement, perception, plan and
grasp), 640x480 RGB-D render time, the free-space move home -> pre-grasp kinematic (what sim_world's
`kinematic_free_space` does) against the same path in dynamics, and the quasi-random success rate
(benchmarks/grasps.py), printed as JSON.

Usage: python benchmarks/sim.py [--trials 200] [--split set_a] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections import Counter

import numpy as np

# pybullet's C code prints on stdout: send fd 1 to stderr until the JSON is printed
_STDOUT = os.dup(1)
os.dup2(2, 1)

from grasps import quasi_random, sobol_controls  # noqa: E402

from cassl_base import description as rd  # noqa: E402
from cassl_base import grasp_pose  # noqa: E402
from cassl_sim import camera, objects  # noqa: E402
from cassl_sim.gym_env import GraspEnv  # noqa: E402
from cassl_sim.world import JointPath, SimWorld  # noqa: E402


def render_times(use_egl: bool, frames: int) -> dict:
    """A new scene's frame (the clean render and its noise) and a still scene's (one render shared by its frames:
    the noise alone)."""
    world = SimWorld(seed=0, use_egl=use_egl)
    try:
        world.place(objects.get(objects.splits()["set_a"][0]))
        world.render()  # first frame builds the GL state
        fresh, still = [], []
        for _ in range(frames):
            t0 = time.perf_counter()
            pos, rot = world.camera_pose()
            camera.with_noise(camera.render_clean(world.pb, pos, rot, world.intrinsics, world.renderer), world.rng)
            fresh.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            world.render()
            still.append(time.perf_counter() - t0)
        return {"renderer": "egl" if world.egl else "tiny", "median_s": float(np.median(fresh)),
                "p95_s": float(np.percentile(fresh, 95)), "still_scene_median_s": float(np.median(still))}
    finally:
        world.close()


def transit_times(n: int, seed: int) -> dict:
    """Home -> pre-grasp of n quasi-random grasps (at 0.8 of the velocity limits): set kinematically with
    checks every 0.02 rad, and followed by the motors in physics; the same paths."""
    world = SimWorld(seed=seed, use_egl=False)
    kinematic, dynamic, rng = [], [], np.random.default_rng(seed)
    try:
        for k, (theta, alpha, beta, height, _, _) in enumerate(sobol_controls(n, seed)):
            world.clear_objects()
            world.reset_robot()
            placed = world.place(objects.get(objects.splits()["set_a"][k % 10]))
            lo, hi = world.object_bounds(placed)
            pos, quat = grasp_pose.grasp_pose(float(rng.uniform(lo[0], hi[0])), float(rng.uniform(lo[1], hi[1])),
                                              hi[2], lo[2], height, alpha, beta, theta)
            q_pre = world.ik(pos - grasp_pose.approach_axis(quat) * grasp_pose.PRE_GRASP_DISTANCE, quat)
            if q_pre is None:
                continue
            path = JointPath.through([rd.HOME, q_pre], 0.8)
            t0 = time.perf_counter()
            world.move_kinematic(path)
            kinematic.append(time.perf_counter() - t0)
            world.reset_robot()
            t0 = time.perf_counter()
            world.start_path(path)
            while not world.path_done():
                world.step()
            dynamic.append(time.perf_counter() - t0)
    finally:
        world.close()
    return {"paths": len(kinematic), "kinematic_median_s": float(np.median(kinematic)),
            "kinematic_p95_s": float(np.percentile(kinematic, 95)), "dynamic_median_s": float(np.median(dynamic)),
            "dynamic_p95_s": float(np.percentile(dynamic, 95))}


def trials(n: int, split: str, seed: int) -> dict:
    """n quasi-random trials of the one trial: the whole trial's wall and CPU seconds, the success rate."""
    env = GraspEnv(split=split, use_egl=True)
    renderer = "egl" if env.robot.world.egl else "tiny"
    grasps = list(quasi_random(env, n, env.objects, seed))
    env.close()
    wall, cpu = [g.wall_s for g in grasps], [g.cpu_s for g in grasps]
    outcomes = Counter(g.outcome for g in grasps)
    return {"trials": n, "renderer": renderer, "median_s": float(np.median(wall)),
            "p95_s": float(np.percentile(wall, 95)), "cpu_median_s": float(np.median(cpu)),
            "success_rate": outcomes["success"] / n, "outcomes": dict(sorted(outcomes.items()))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--paths", type=int, default=40, help="free-space paths timed kinematic and dynamic")
    parser.add_argument("--split", default="set_a")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    batch = trials(args.trials, args.split, args.seed)
    out = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "one_trial": {k: batch[k] for k in ("trials", "renderer", "median_s", "p95_s", "cpu_median_s")},
        "transit_home_to_pre_grasp": transit_times(args.paths, args.seed),
        "render_640x480": render_times(True, 20),
        "render_640x480_tiny": render_times(False, 5),
        "quasi_random": {"split": args.split, "seed": args.seed,
                         **{k: batch[k] for k in ("trials", "success_rate", "outcomes")}},
    }
    sys.stdout.flush()
    os.write(_STDOUT, (json.dumps(out, indent=2) + "\n").encode())
    os._exit(0)  # it built planners (cassl_sim.gym_env)


if __name__ == "__main__":
    main()
