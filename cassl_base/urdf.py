"""A URDF's joints as transforms (ROS-free, numpy only): what forward kinematics and /tf are computed from.

Each joint carries its origin (parent link -> joint frame) and, for a moving joint, its unit axis in the joint
frame: revolute and continuous joints turn about it, prismatic ones slide along it, fixed ones only carry their
origin. Floating and planar joints are refused.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from cassl_base.transforms import axis_angle, rpy_matrix

KINDS = ("fixed", "revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    kind: str  # one of KINDS
    parent: str
    child: str
    origin: np.ndarray  # 4x4 parent link -> joint frame
    axis: np.ndarray | None  # unit axis in the joint frame; None for a fixed joint

    def transform(self, position: float = 0.0) -> np.ndarray:
        """4x4 parent link -> child link with the joint at `position` (rad or m)."""
        if self.axis is None:
            return self.origin
        motion = np.eye(4)
        if self.kind == "prismatic":
            motion[:3, 3] = self.axis * position
        else:
            motion[:3, :3] = axis_angle(self.axis, position)
        return self.origin @ motion


def _floats(text: str | None, default: str = "0 0 0") -> list[float]:
    return [float(v) for v in (text or default).split()]


def urdf_joints(text: str) -> tuple[UrdfJoint, ...]:
    """The joints of a URDF document, in document order; ValueError naming a joint of an unsupported kind."""
    joints = []
    for el in ET.fromstring(text).iter("joint"):
        kind = el.get("type")
        if kind not in KINDS:
            raise ValueError(f"joint '{el.get('name')}' is {kind}: only {', '.join(KINDS)} joints are supported")
        origin = el.find("origin")
        t = np.eye(4)
        if origin is not None:
            t[:3, :3] = rpy_matrix(*_floats(origin.get("rpy")))
            t[:3, 3] = _floats(origin.get("xyz"))
        axis = None
        if kind != "fixed":
            axis_el = el.find("axis")
            a = np.array(_floats(axis_el.get("xyz") if axis_el is not None else None, "1 0 0"))
            axis = a / np.linalg.norm(a)
        joints.append(UrdfJoint(el.get("name"), kind, el.find("parent").get("link"), el.find("child").get("link"),
                                t, axis))
    return tuple(joints)
