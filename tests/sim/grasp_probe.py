"""Run in a process of its own (it builds planners: it leaves with os._exit): grasps of the project's one trial
(cassl/Grasp-v0 over the in-process robot) that the sim's physics must get right, each object standing upright
at one pose and grasped at its detection box's centre; prints one JSON line of their outcomes."""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys

import numpy as np

from cassl_sim import objects
from cassl_sim import world as world_module
from cassl_sim.gym_env import GraspEnv

POSE = (0.63, 0.0, 0.0)


def grasp(env: GraspEnv, object_id: str, theta=0.0, height=0.5, mode=1, force=40.0) -> tuple[str, str]:
    """The outcome of one grasp, and a digest of what the camera saw before it."""
    obs, _ = env.reset(seed=0, options={"object_id": object_id, "pose": POSE})
    x, y, w, h = obs["box"]
    action = {"patch": np.array([x + w / 2, y + h / 2], np.float32),
              "controls": np.array([theta, 0.0, 0.0, height, mode, force], np.float32)}
    outcome = env.step(action)[4]["outcome"]
    seen = hashlib.sha256(obs["rgb"].tobytes() + obs["depth"].tobytes()).hexdigest()
    return outcome, seen


def main() -> None:
    env = GraspEnv(split="A", use_egl=False)
    thetas = np.linspace(-math.pi, math.pi, 6, endpoint=False)
    out = {
        "box": grasp(env, "box_05x05x05")[0],
        "strong": grasp(env, "rand_050", height=0.7, force=60.0)[0],
        "weak": grasp(env, "rand_050", height=0.7, force=15.0)[0],
        "pinch": [grasp(env, "cyl_04x08", float(t), 0.3, mode=0)[0] for t in thetas],
        "wide": [grasp(env, "cyl_04x08", float(t), 0.3, mode=2)[0] for t in thetas],
        "repeat": [grasp(env, "rand_120", 0.3, 0.4, 2, 30.0) for _ in range(2)],
    }
    filler = objects.primitive("filler", "box", (0.03, 0.03, 0.03), mass=0.05, friction=0.5)
    for _ in range(world_module.REBUILD_AFTER):  # the next reset builds the world anew
        env.robot.world.clear_objects()
        env.robot.world.place(filler, 0.5, 0.2, 0.0, random_tilt=False, settle=False)
    out["rebuilt"] = grasp(env, "rand_120", 0.3, 0.4, 2, 30.0)
    out["removed_after"] = env.robot.world.removed
    env.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
