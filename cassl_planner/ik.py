"""Inverse kinematics of the 7-DOF arm: damped least squares with joint-limit wrapping and random restarts.

The continuous roll joints are wrapped into [-pi, pi] (the model's limits) after every step, the others are
clamped to their limits. A solve tries the given seed, then HOME, then uniformly random seeds from `rng`
until one converges within the tolerances or `restarts` seeds are spent: a count, not a deadline, so the
answer does not depend on how loaded the machine is. An optional `accept(q)` (e.g. "collision-free") makes a
converged solution that fails it count as a failed restart.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cassl_base import description as rd
from cassl_planner.chain import Chain, tcp_chain

STALL_ITERATIONS = 8  # a seed is given up after this many steps without a 1% better error
LOWER = np.array(rd.ARM_LOWER)
UPPER = np.array(rd.ARM_UPPER)


def wrap(q: np.ndarray) -> np.ndarray:
    """Wrap the continuous joints into [-pi, pi] and clamp every joint to its limits (the sim's rule)."""
    return np.array(rd.wrap_to_limits(q, clamp=True))


def rotation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Axis-angle vector (base_link) turning `current` into `target`."""
    r = target @ current.T
    angle = math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2)))
    if angle < 1e-9:
        return np.zeros(3)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if angle > math.pi - 1e-4:  # near pi the antisymmetric part vanishes: take the axis from the diagonal
        k = int(np.argmax(np.diag(r)))
        axis = (r[k] + r[:, k]) / 2
        axis[k] = r[k, k] + 1
        return axis / np.linalg.norm(axis) * angle
    return v / (2 * math.sin(angle)) * angle


@dataclass
class IKResult:
    """A solution (None if none), the seeds tried, and the last solution `accept` turned down (if any)."""

    q: np.ndarray | None
    attempts: int
    seconds: float
    rejected: np.ndarray | None = None


class ArmIK:
    """Damped-least-squares IK for a chain (the TCP chain by default)."""

    def __init__(self, chain: Chain | None = None, position_tolerance: float = 1e-3,
                 angle_tolerance: float = 0.01, iterations: int = 60, damping: float = 0.05) -> None:
        self.chain = chain or tcp_chain()
        self.position_tolerance = position_tolerance
        self.angle_tolerance = angle_tolerance
        self.iterations = iterations
        self.damping = damping

    def converge(self, position, rotation, seed) -> np.ndarray | None:
        """Iterate from one seed; the wrapped solution or None if it does not converge."""
        q = wrap(np.asarray(seed, dtype=float))
        target_p, target_r = np.asarray(position, dtype=float), np.asarray(rotation, dtype=float)
        lam2 = self.damping ** 2
        best, since = math.inf, 0
        for _ in range(self.iterations):
            pos, rot, jac = self.chain.jacobian(q)
            dp = target_p - pos
            dr = rotation_error(rot, target_r)
            if np.linalg.norm(dp) < self.position_tolerance and np.linalg.norm(dr) < self.angle_tolerance:
                return q
            err = np.concatenate([dp, dr])
            size = float(np.linalg.norm(err))
            best, since = (size, 0) if size < 0.99 * best else (best, since + 1)
            if since >= STALL_ITERATIONS:  # stuck against the limits or in a local minimum
                return None
            step = jac.T @ np.linalg.solve(jac @ jac.T + lam2 * np.eye(6), err)
            scale = min(1.0, 0.5 / max(1e-12, float(np.max(np.abs(step)))))  # at most 0.5 rad per joint
            q = wrap(q + scale * step)
        return None

    def solve(self, position, rotation, rng: np.random.Generator, seed=None, restarts: int = 20,
              accept: Callable[[np.ndarray], bool] | None = None) -> IKResult:
        """Joint positions placing the chain's tip at (position, 3x3 rotation) in base_link."""
        t0 = time.perf_counter()
        seeds = ([np.asarray(seed, dtype=float)] if seed is not None else []) + [np.array(rd.HOME)]
        rejected = None
        attempts = 0
        while attempts < restarts:
            start = seeds[attempts] if attempts < len(seeds) else rng.uniform(LOWER, UPPER)
            attempts += 1
            q = self.converge(position, rotation, start)
            if q is None:
                continue
            if accept is None or accept(q):
                return IKResult(q, attempts, time.perf_counter() - t0)
            rejected = q
        return IKResult(None, attempts, time.perf_counter() - t0, rejected)


def line_waypoints(ik: ArmIK, q_start, positions, rotation, max_jump: float = 0.3) -> np.ndarray | None:
    """Joints along TCP positions (one rotation), each IK seeded from the last; None if a point has no
    solution or the arm would jump more than `max_jump` rad between neighbours (not a straight line)."""
    waypoints = [np.asarray(q_start, dtype=float)]
    for position in positions:
        q = ik.converge(position, rotation, waypoints[-1])
        if q is None or np.max(np.abs(q - waypoints[-1])) > max_jump:
            return None
        waypoints.append(q)
    return np.array(waypoints)
