"""Grasp geometry: from a patch centre in the image and the controls (h_G, alpha, beta, theta) to the
grasp, pre-grasp, approach and lift poses of the TCP (grasp_frame) in base_link (ROS-free).

x_G, y_G are where the camera ray through the patch centre meets the object: the depth image's median
around that pixel, back-projected and transformed into base_link (or, without a depth reading there, the
ray's intersection with the plane z = H_pc). The pose itself is cassl_base.grasp_pose's (the same
convention the simulated trial uses): z_G = h_G * (H_pc - H_table) + H_table and
R = Rx(alpha) Ry(beta) R_down Rx(theta). The pre-grasp is PRE_GRASP_DISTANCE back along the approach
axis; the approach is the straight line from there to the grasp; the lift raises the grasp LIFT_HEIGHT.
`grasp_motions` turns the approach and the lift into joint waypoints by IK along the lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cassl_base import grasp_pose as gp
from cassl_base.camera import Intrinsics
from cassl_base.motion import LIFT_HEIGHT
from cassl_base.transforms import quaternion_matrix
from cassl_planner.ik import ArmIK, line_waypoints

DEPTH_WINDOW = 2  # px either side of the patch centre for the depth median


def pixel_ray(u: float, v: float, intr: Intrinsics, camera_rotation: np.ndarray) -> np.ndarray:
    """Unit direction in base_link of the ray through pixel (u, v)."""
    d = camera_rotation @ np.array([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, 1.0])
    return d / np.linalg.norm(d)


def patch_point(u: float, v: float, depth: np.ndarray | None, intr: Intrinsics, camera_position: np.ndarray,
                camera_rotation: np.ndarray, fallback_z: float) -> np.ndarray:
    """The 3-D point (base_link) seen at pixel (u, v): from the depth image, else on the plane z = fallback_z."""
    ray = pixel_ray(u, v, intr, camera_rotation)
    forward = float(ray @ camera_rotation[:, 2])  # cos of the angle to the optical axis
    if depth is not None:
        r, c = int(round(v)), int(round(u))
        window = depth[max(0, r - DEPTH_WINDOW):r + DEPTH_WINDOW + 1, max(0, c - DEPTH_WINDOW):c + DEPTH_WINDOW + 1]
        values = window[np.isfinite(window)]
        if values.size:
            return camera_position + ray * float(np.median(values)) / forward
    if abs(ray[2]) < 1e-9:
        raise ValueError("the pixel's ray never meets the plane")
    return camera_position + ray * (fallback_z - camera_position[2]) / ray[2]


@dataclass(frozen=True)
class GraspPoses:
    """TCP poses in base_link (positions [m], 3x3 rotations; one orientation for the whole grasp)."""

    grasp: np.ndarray
    pre_grasp: np.ndarray
    lift: np.ndarray
    rotation: np.ndarray

    @property
    def quaternion(self) -> tuple[float, float, float, float]:
        return gp.rotation_to_quaternion(self.rotation)

    @property
    def axis(self) -> np.ndarray:
        """The approach direction (unit, base_link): pre-grasp towards grasp."""
        return self.rotation[:, 0]

    def approach(self, steps: int) -> np.ndarray:
        """Positions along the straight approach line, pre-grasp to grasp (steps + 1 points)."""
        return np.linspace(self.pre_grasp, self.grasp, steps + 1)

    def lift_line(self, steps: int) -> np.ndarray:
        """Positions along the straight lift, grasp to lift (steps + 1 points)."""
        return np.linspace(self.grasp, self.lift, steps + 1)


def grasp_poses(x: float, y: float, height_pc: float, table_height: float, h: float, alpha: float, beta: float,
                theta: float, pre_grasp_distance: float = gp.PRE_GRASP_DISTANCE,
                lift_height: float = LIFT_HEIGHT) -> GraspPoses:
    """The poses for grasp controls at (x_G, y_G) in base_link (angles in rad, h in [0, 1])."""
    position, quaternion = gp.grasp_pose(x, y, height_pc, table_height, h, alpha, beta, theta)
    rotation = quaternion_matrix(quaternion)
    return GraspPoses(position, position - rotation[:, 0] * pre_grasp_distance,
                      position + np.array([0.0, 0.0, lift_height]), rotation)


def grasp_poses_at_pixel(u: float, v: float, depth: np.ndarray | None, intr: Intrinsics,
                         camera_position: np.ndarray, camera_rotation: np.ndarray, height_pc: float,
                         table_height: float, h: float, alpha: float, beta: float, theta: float) -> GraspPoses:
    """grasp_poses with x_G, y_G from the patch centre (u, v) in the image."""
    point = patch_point(u, v, depth, intr, camera_position, camera_rotation, height_pc)
    return grasp_poses(float(point[0]), float(point[1]), height_pc, table_height, h, alpha, beta, theta)


def grasp_motions(ik: ArmIK, poses: GraspPoses, q_pre, steps: int = 6) -> tuple[np.ndarray, np.ndarray] | None:
    """Joint waypoints of the straight approach (from q_pre, the pre-grasp solution) and of the lift, or
    None where IK breaks the line. Not collision-checked: the approach ends on the object or the table by
    design (the executor stops it on contact); time them with timing.parameterise."""
    approach = line_waypoints(ik, q_pre, poses.approach(steps)[1:], poses.rotation)
    if approach is None:
        return None
    lift = line_waypoints(ik, approach[-1], poses.lift_line(steps)[1:], poses.rotation)
    return None if lift is None else (approach, lift)

