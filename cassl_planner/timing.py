"""Time parameterisation of a joint-space path: every segment gets a trapezoidal velocity profile (rest to
rest, within each joint's velocity and acceleration limits), sampled every `dt` seconds (ROS-free).

The path is followed exactly (straight segments between the planner's waypoints, which were checked for
collisions), stopping at each corner; simplification leaves few corners.
"""

from __future__ import annotations

import math

import numpy as np


def _segment(delta: np.ndarray, vmax: np.ndarray, amax: np.ndarray, dt: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times, path fractions s in [0, 1] and ds/dt of one rest-to-rest segment, sampled every dt."""
    moving = np.abs(delta) > 1e-12
    if not moving.any():
        return np.zeros(1), np.zeros(1), np.zeros(1)
    sd_max = float(np.min(vmax[moving] / np.abs(delta[moving])))
    sdd = float(np.min(amax[moving] / np.abs(delta[moving])))
    if sd_max * sd_max / sdd >= 1.0:  # never reaches full speed: triangle
        t_acc = math.sqrt(1.0 / sdd)
        sd_max, t_cruise = sdd * t_acc, 0.0
    else:
        t_acc = sd_max / sdd
        t_cruise = (1.0 - sd_max * t_acc) / sd_max
    total = 2 * t_acc + t_cruise
    times = np.append(np.arange(0.0, total, dt), total)
    if len(times) > 2 and total - times[-2] < dt / 2:  # avoid a sliver at the end
        times = np.delete(times, -2)
    s, sd = np.empty_like(times), np.empty_like(times)
    for k, t in enumerate(times):
        if t < t_acc:
            s[k], sd[k] = 0.5 * sdd * t * t, sdd * t
        elif t < t_acc + t_cruise:
            s[k], sd[k] = 0.5 * sdd * t_acc ** 2 + sd_max * (t - t_acc), sd_max
        else:
            r = max(0.0, total - t)
            s[k], sd[k] = 1.0 - 0.5 * sdd * r * r, sdd * r
    s[-1], sd[-1] = 1.0, 0.0
    return times, s, sd


def parameterise(waypoints, velocity_limits, acceleration_limits, velocity_scale: float = 1.0,
                 dt: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (from 0, strictly increasing), positions (n x J) and velocities (n x J) through `waypoints`."""
    wp = np.asarray(waypoints, dtype=float)
    vmax = np.asarray(velocity_limits, dtype=float) * velocity_scale
    amax = np.asarray(acceleration_limits, dtype=float)
    times, positions, velocities = [0.0], [wp[0]], [np.zeros(wp.shape[1])]
    for a, b in zip(wp[:-1], wp[1:]):
        delta = b - a
        t, s, sd = _segment(delta, vmax, amax, dt)
        if len(t) < 2:
            continue
        offset = times[-1]
        for k in range(1, len(t)):
            times.append(offset + t[k])
            positions.append(a + s[k] * delta)
            velocities.append(sd[k] * delta)
    return np.array(times), np.array(positions), np.array(velocities)
