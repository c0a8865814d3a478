"""From the paper's grasp controls to a gripper (TCP) pose in base_link (ROS-free; issue 4 reuses it).

The TCP is `grasp_frame` (description.TCP_OFFSET along the approach axis from gripper_link), about
where the fingertips meet once closed; the open fingertips reach TCP_TIP_REACH (1.5 cm) beyond it, so at
h_G = 0 a vertical approach ends on the table (the approach is a guarded move that stops there).
Tool axes: x = approach (out of the palm), y = closing direction (finger A towards B/C), z = spread axis.

  position    = (x_G, y_G, z_G) with z_G = h_G * (H_pc - H_table) + H_table
  orientation = Rx(alpha) * Ry(beta) * R_down * Rx_tool(theta)

R_down points the approach straight down with the closing direction along base_link y; alpha tilts the
approach about base_link x (towards -y/+y), beta about base_link y (towards/away from the robot), theta
turns the hand about its own approach axis.
"""

from __future__ import annotations

import math

import numpy as np

R_DOWN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # columns: tool x, y, z in base_link
PRE_GRASP_DISTANCE = 0.10  # m back along the approach axis


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def grasp_height(h: float, height_pc: float, table_height: float) -> float:
    """z_G = h_G * (H_pc - H_table) + H_table."""
    return h * (height_pc - table_height) + table_height


def grasp_rotation(theta: float, alpha: float, beta: float) -> np.ndarray:
    """3x3 rotation of the TCP in base_link."""
    return _rx(alpha) @ _ry(beta) @ R_DOWN @ _rx(theta)


def rotation_to_quaternion(r: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) quaternion of a rotation matrix."""
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return x, y, z, w


def grasp_pose(x: float, y: float, height_pc: float, table_height: float, h: float, alpha: float, beta: float,
               theta: float) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """TCP position and (x, y, z, w) quaternion in base_link for one set of controls (angles in rad)."""
    position = np.array([x, y, grasp_height(h, height_pc, table_height)])
    return position, rotation_to_quaternion(grasp_rotation(theta, alpha, beta))


def approach_axis(quaternion_or_rotation) -> np.ndarray:
    """Unit approach direction (tool x) in base_link."""
    r = np.asarray(quaternion_or_rotation, dtype=float)
    if r.shape != (3, 3):
        x, y, z, w = r
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return r[:, 0]
