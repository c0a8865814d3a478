"""Forward kinematics of the robot model, read from the robot description's generated URDF (ROS-free, numpy only).

A `Chain` is the list of joints (cassl_base.urdf) from `base_link` to one link, revolute or fixed.
`tcp_chain()` reaches the gripper's `grasp_frame` through the 7 arm joints.
(The camera's pose is cassl_base.description.camera_pose(); tests check it against `chain_to(CAMERA_FRAME)`.)
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from cassl_base import description as rd
from cassl_base.transforms import axis_angle
from cassl_base.urdf import UrdfJoint, urdf_joints


class Chain:
    """Joints from base_link to a tip link; `active` names the moving joints in the order q is given.

    Consecutive fixed transforms are merged at construction, so forward kinematics costs one 4x4 product
    and one axis rotation per moving joint.
    """

    def __init__(self, joints: list[UrdfJoint], active: tuple[str, ...]) -> None:
        moving = [j.name for j in joints if j.axis is not None]
        if moving != list(active):
            raise ValueError(f"chain moves {moving}, expected {list(active)}")
        self.active = active
        self.prefixes: list[np.ndarray] = []  # fixed transform before each moving joint
        self.axes: list[np.ndarray] = []
        t = np.eye(4)
        for joint in joints:
            t = t @ joint.origin
            if joint.axis is not None:
                self.prefixes.append(t)
                self.axes.append(joint.axis)
                t = np.eye(4)
        self.suffix = t  # fixed transform from the last moving joint to the tip

    def forward(self, q) -> tuple[np.ndarray, np.ndarray, list[tuple[np.ndarray, np.ndarray]]]:
        """Tip position, tip rotation and, per active joint, its (origin, world axis) for the Jacobian."""
        t = np.eye(4)
        axes = []
        r = np.eye(4)
        for prefix, axis, angle in zip(self.prefixes, self.axes, q):
            t = t @ prefix
            axes.append((t[:3, 3].copy(), t[:3, :3] @ axis))
            r[:3, :3] = axis_angle(axis, angle)
            t = t @ r
        t = t @ self.suffix
        return t[:3, 3], t[:3, :3], axes

    def pose(self, q=()) -> tuple[np.ndarray, np.ndarray]:
        """Tip position and rotation in base_link."""
        pos, rot, _ = self.forward(q)
        return pos, rot

    def jacobian(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tip position, rotation and the 6xN geometric Jacobian (linear rows first)."""
        pos, rot, axes = self.forward(q)
        origins = np.array([o for o, _ in axes])
        dirs = np.array([a for _, a in axes])
        return pos, rot, np.vstack([np.cross(dirs, pos - origins).T, dirs.T])

@lru_cache(maxsize=None)
def _joints_by_child() -> dict[str, UrdfJoint]:
    return {joint.child: joint for joint in urdf_joints(rd.urdf(include_head=True))}


def chain_to(link: str, active: tuple[str, ...] = ()) -> Chain:
    """The chain from base_link to `link`."""
    by_child = _joints_by_child()
    joints = []
    while link != rd.BASE_FRAME:
        if link not in by_child:
            raise KeyError(f"link '{link}' is not connected to {rd.BASE_FRAME}")
        joint = by_child[link]
        joints.append(joint)
        link = joint.parent
    return Chain(joints[::-1], active)


@lru_cache(maxsize=None)
def tcp_chain() -> Chain:
    """base_link -> grasp_frame through the 7 arm joints."""
    return chain_to(rd.TCP_FRAME, rd.ARM_JOINTS)

