"""Straight-line motions of the TCP: the approach, the back-off from the table and the lift, as timed joint
trajectories (ROS-free). IK at points along each line; each segment timed for the TCP's speed, slower where a
joint would pass JOINT_SPEED_SHARE of its velocity limit."""

from __future__ import annotations

import numpy as np

from cassl_base import description as rd
from cassl_base.motion import APPROACH_SPEED, HOLD_TIME, LIFT_HEIGHT, LIFT_SPEED, TABLE_BACKOFF
from cassl_planner.grasp import GraspPoses
from cassl_planner.ik import ArmIK, line_waypoints
from cassl_planner.joint_trajectory import Trajectory

LINE_STEPS = 6  # IK waypoints along the approach and the lift
JOINT_SPEED_SHARE = 0.9  # of each joint's velocity limit, at most, on the straight lines
SHOULDER_LIFT = 0.3  # rad the shoulder rises when no straight lift exists


def timed_line(ik: ArmIK, waypoints: np.ndarray, speed: float) -> Trajectory:
    """Waypoints of a straight TCP line timed for `speed` m/s of the TCP; the first point (t = 0) is where the
    arm is."""
    wp = np.asarray(waypoints, dtype=float)
    tips = np.array([ik.chain.pose(q)[0] for q in wp])
    limits = np.asarray(rd.ARM_VELOCITY) * JOINT_SPEED_SHARE
    segments = [max(float(np.linalg.norm(b - a)) / speed, float(np.max(np.abs(qb - qa) / limits)), 1e-3)
                for a, b, qa, qb in zip(tips[:-1], tips[1:], wp[:-1], wp[1:])]
    return Trajectory(np.concatenate([[0.0], np.cumsum(segments)]), wp)


def tcp_line(ik: ArmIK, q_now: np.ndarray, offset: np.ndarray, steps: int) -> np.ndarray | None:
    """Joint waypoints moving the TCP straight by `offset` [m] from where `q_now` puts it, orientation kept
    (IK at `steps` points along the line); None where IK breaks the line."""
    position, rotation = ik.chain.pose(q_now)
    line = np.linspace(position, position + offset, steps + 1)[1:]
    return line_waypoints(ik, q_now, line, rotation)


def approach(ik: ArmIK, q_pre, poses: GraspPoses) -> Trajectory | None:
    """From the pre-grasp (joints q_pre) straight along the approach axis to the grasp; None where IK breaks
    the line."""
    waypoints = line_waypoints(ik, q_pre, poses.approach(LINE_STEPS)[1:], poses.rotation)
    return None if waypoints is None else timed_line(ik, waypoints, APPROACH_SPEED)


def back_off(ik: ArmIK, q_now: np.ndarray, poses: GraspPoses) -> Trajectory | None:
    """TABLE_BACKOFF back along the approach axis from q_now (where a guarded approach stopped on the table:
    the open fingertips first swing down as they close); None where no straight line exists."""
    waypoints = tcp_line(ik, q_now, -poses.axis * TABLE_BACKOFF, 2)
    return None if waypoints is None else timed_line(ik, waypoints, APPROACH_SPEED)


def lift(ik: ArmIK, q_now: np.ndarray) -> Trajectory:
    """Straight up LIFT_HEIGHT from q_now, else up by the shoulder (SHOULDER_LIFT, as far as its limit allows); then
    HOLD_TIME still at the top, so a judge can look as soon as it ends."""
    q_now = np.asarray(q_now, dtype=float)
    waypoints = tcp_line(ik, q_now, np.array([0.0, 0.0, LIFT_HEIGHT]), LINE_STEPS)
    if waypoints is None:
        q_up = np.array(q_now)
        q_up[1] = max(q_up[1] - SHOULDER_LIFT, rd.ARM_LOWER[1])  # up, but not past the shoulder's limit
        waypoints = np.array([q_now, q_up])
    line = timed_line(ik, waypoints, LIFT_SPEED)
    return Trajectory(np.append(line.times, line.times[-1] + HOLD_TIME), np.vstack([line.positions,
                                                                                      line.positions[-1]]))
