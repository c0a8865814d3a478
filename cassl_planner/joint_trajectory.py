"""A timed joint trajectory of the arm and its trajectory_msgs/JointTrajectory (no rclpy): what the planner
answers, what the trial's straight lines are, what the arm is sent."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from cassl_base import description as rd
from cassl_base.ros_time import duration_msg, to_seconds


@dataclass(frozen=True)
class Trajectory:
    """A timed joint trajectory of the arm (ARM_JOINTS order): times from 0 [s], positions (n, 7) and, where
    the planner gave them, velocities (n, 7; empty otherwise)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))


def trajectory_msg(trajectory: Trajectory) -> JointTrajectory:
    """The trajectory as a JointTrajectory of the arm's joints (velocities only where it has them)."""
    velocities = trajectory.velocities if len(trajectory.velocities) else [()] * len(trajectory.times)
    points = [JointTrajectoryPoint(positions=[float(v) for v in q], velocities=[float(v) for v in qd],
                                   time_from_start=duration_msg(float(t)))
              for t, q, qd in zip(trajectory.times, trajectory.positions, velocities)]
    return JointTrajectory(joint_names=list(rd.ARM_JOINTS), points=points)


def trajectory_of(msg: JointTrajectory) -> Trajectory:
    """A planner's JointTrajectory of the arm's joints (in any order) as a Trajectory."""
    order = [list(msg.joint_names).index(j) for j in rd.ARM_JOINTS]
    with_velocities = all(len(p.velocities) for p in msg.points)
    return Trajectory(np.array([to_seconds(p.time_from_start) for p in msg.points]),
                      np.array([[p.positions[i] for i in order] for p in msg.points]),
                      np.array([[p.velocities[i] for i in order] for p in msg.points]) if with_velocities
                      else np.zeros((0, 7)))
