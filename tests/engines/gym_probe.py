"""Run in a process of its own (it builds planners: it leaves with os._exit): the Gymnasium environment through
gymnasium's env_checker, reset's options (two refused, one placement chosen twice), then 8 steps of a vector of
2; prints one JSON line of what it saw."""

from __future__ import annotations

import json
import os
import sys

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import cassl_sim.gym_env  # noqa: F401  (registers cassl/Grasp-v0)


def main() -> None:
    env = gym.make("cassl/Grasp-v0", split="A")
    check_env(env.unwrapped, skip_render_check=True)
    refusals = []
    for options in ({"colour": "red"}, {"object_id": "no_such_object"}):
        try:
            env.reset(seed=0, options=options)
        except ValueError as e:
            refusals.append(str(e))
    chosen = [env.reset(seed=s, options={"object_id": "rand_120", "placement": 7})[0]["box"].tolist() for s in (1, 2)]
    env.close()
    vec = gym.vector.SyncVectorEnv([lambda: gym.make("cassl/Grasp-v0", split="A") for _ in range(2)])
    obs, _ = vec.reset(seed=3)
    rewards, outcomes = [], []
    for _ in range(8):
        action = vec.action_space.sample()
        action["patch"][:] = obs["box"][:, :2] + obs["box"][:, 2:] / 2  # the box's centre
        obs, reward, terminated, _, info = vec.step(action)
        rewards.append(reward.tolist())
        outcomes.append([str(o) for o in info["outcome"]] if "outcome" in info else [])  # else: the autoreset
    vec.close()
    print(json.dumps({"rewards": rewards, "outcomes": outcomes, "box_shape": list(np.shape(obs["box"])),
                      "refusals": refusals, "chosen": chosen}))


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
