"""Quasi-random grasps through the project's one trial (cassl/Grasp-v0 over the in-process robot), for the
benchmarks that ask the sim's physics something: the six controls from a scrambled Sobol draw over Table I, the
patch centre uniform in the detection's box (as the batch's design rows are grasped). A process that made an
environment leaves with os._exit (cassl_sim.gym_env)."""
from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from cassl_sim.gym_env import HIGH, LOW, MODE, GraspEnv, NotDetected


@dataclass(frozen=True)
class Grasp:
    """One grasp: its object and placement seed, controls, the outcome's name (no_detection: the placement was
    not seen), and the whole trial's CPU and wall seconds (reset, placement and perception included)."""

    index: int
    object_id: str
    placement: int
    controls: np.ndarray
    outcome: str
    cpu_s: float
    wall_s: float


def sobol_controls(n: int, seed: int) -> np.ndarray:
    """The first n points of a scrambled Sobol sequence over Table I (mode: the third of [0, 1) it falls in)."""
    points = qmc.Sobol(d=len(LOW), scramble=True, seed=seed).random_base2(max(0, math.ceil(math.log2(max(n, 1)))))
    values = LOW + points[:n] * (HIGH - LOW)
    values[:, MODE] = np.minimum(2, np.floor(points[:n, MODE] * 3))
    return values


def box_patch(box: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A pixel uniform in the detection's box [x, y, w, h]."""
    x, y, w, h = (int(v) for v in box)
    return np.array([x + rng.integers(0, w), y + rng.integers(0, h)], np.float32)


def quasi_random(env: GraspEnv, n: int, object_ids: Sequence[str], seed: int) -> Iterator[Grasp]:
    """n grasps cycling through the objects, each placed with its own seed (drawn from `seed`)."""
    rng = np.random.default_rng(seed)
    for k, values in enumerate(sobol_controls(n, seed)):
        object_id, placement = object_ids[k % len(object_ids)], int(rng.integers(2 ** 31))
        cpu0, wall0 = time.process_time(), time.perf_counter()
        try:
            obs, _ = env.reset(seed=seed, options={"object_id": object_id, "placement": placement})
        except NotDetected:
            outcome = "no_detection"
        else:
            outcome = env.step({"patch": box_patch(obs["box"], rng), "controls": values.astype(np.float32)})[4][
                "outcome"]
        yield Grasp(k, object_id, placement, values, outcome, time.process_time() - cpu0, time.perf_counter() - wall0)
