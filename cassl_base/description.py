"""The Fetch with a Robotiq-3-finger-like hand: joint names, limits, home pose and a generated URDF (ROS-free).

Kinematics are Fetch's published joint origins and limits (base_link -> torso -> 7-DOF arm -> gripper_axis,
plus the head camera frames); collision shapes are primitives. The torso and head joints are fixed at
`TORSO_LIFT`, `HEAD_PAN`, `HEAD_TILT` (the experiment moves only the arm and the hand). The stock parallel
gripper is replaced by a Robotiq-3-finger-like hand mounted at `gripper_axis` (cassl_base.hand: its modes;
cassl_sim.gripper: the sim's control model of it). This is the robot, not the simulator: the sim builds its
body from `urdf()`, the planner its collision world and IK, and perception takes the head camera's
extrinsics from `camera_pose()` (on a real robot, from the robot's own description or parameters).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# ---- arm (Fetch's published figures) ------------------------------------------------------------------------
ARM_JOINTS: tuple[str, ...] = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "upperarm_roll_joint",
    "elbow_flex_joint",
    "forearm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)
# Continuous joints (upperarm, forearm and wrist roll) are limited to +-pi here so IK results can be checked.
ARM_LOWER: tuple[float, ...] = (-1.6056, -1.221, -math.pi, -2.251, -math.pi, -2.16, -math.pi)
ARM_UPPER: tuple[float, ...] = (1.6056, 1.518, math.pi, 2.251, math.pi, 2.16, math.pi)
ARM_CONTINUOUS: tuple[bool, ...] = (False, False, True, False, True, False, True)
ARM_VELOCITY: tuple[float, ...] = (1.256, 1.454, 1.571, 1.521, 1.571, 2.268, 2.268)  # rad/s
ARM_EFFORT: tuple[float, ...] = (33.82, 131.76, 76.94, 66.18, 29.35, 25.7, 7.36)  # N*m
# Home: arm raised beside the table, hand above it pointing down, out of the head camera's view of the table.
HOME: tuple[float, ...] = (-1.3, -0.6, 0.0, 1.8, 0.0, 1.2, 0.0)

_ARM_ORIGINS = (
    (0.119525, 0.0, 0.34858),  # torso_lift_link -> shoulder_pan_link
    (0.117, 0.0, 0.06),
    (0.219, 0.0, 0.0),
    (0.133, 0.0, 0.0),
    (0.197, 0.0, 0.0),
    (0.1245, 0.0, 0.0),
    (0.1385, 0.0, 0.0),
)
_ARM_AXES = ("0 0 1", "0 1 0", "1 0 0", "0 1 0", "1 0 0", "0 1 0", "1 0 0")
_ARM_LINKS = (
    "shoulder_pan_link",
    "shoulder_lift_link",
    "upperarm_roll_link",
    "elbow_flex_link",
    "forearm_roll_link",
    "wrist_flex_link",
    "wrist_roll_link",
)
# Collision cylinder (radius, length along x) of each arm link; the link spans its child joint's offset.
_ARM_SHAPES = ((0.055, 0.117), (0.055, 0.219), (0.05, 0.133), (0.05, 0.197), (0.045, 0.1245), (0.045, 0.1385),
               (0.04, 0.04))
_ARM_MASS = (2.5, 2.3, 2.2, 1.9, 1.6, 1.5, 1.4)

# ---- torso, head and camera (fixed) -------------------------------------------------------------------------
TORSO_LIFT = 0.386  # m, torso raised fully (Fetch's upper limit 0.38615)
HEAD_PAN = 0.0
HEAD_TILT = 0.95  # rad, looks down at the middle of the workspace
# wrist_roll_link -> gripper_link. Fetch's gripper_axis (0.16645) reaches the stock gripper's grasp point between
# its fingers; the Robotiq hand is bolted to the wrist flange instead, so its palm starts just past the roll joint.
GRIPPER_AXIS_OFFSET = 0.04
CAMERA_FRAME = "head_camera_rgb_optical_frame"
BASE_FRAME = "base_link"

# ---- gripper geometry (metres; palm frame: x = approach, y = closing, z = spread axis) ---------------------
PALM_DEPTH = 0.09  # gripper_link -> palm face along x
PALM_SIZE = (0.09, 0.15, 0.11)  # box x, y, z
FINGER_Y = 0.045  # knuckle offset from the palm centre along y (finger A at +y, B and C at -y)
FINGER_Z = 0.035  # B and C knuckles at z = +-FINGER_Z (A at z = 0)
PROXIMAL = (0.06, 0.018, 0.028)  # box length (x), thickness (y), width (z)
DISTAL = (0.05, 0.016, 0.028)
FINGER_OPEN = -0.35  # proximal angle when open (outward), rad
# Joint ranges leave a margin below the open pose: a joint resting on its limit adds a constraint every step.
PROXIMAL_RANGE = (-0.40, 1.35)
DISTAL_RANGE = (-0.05, 1.5)
SPREAD_RANGE = (-0.35, 0.45)
FINGER_LENGTH = PROXIMAL[0] + DISTAL[0]
OPEN_TIP_DEPTH = PALM_DEPTH + FINGER_LENGTH * math.cos(FINGER_OPEN)  # gripper_link -> open fingertips along x
# The TCP (grasp_frame) sits TCP_TIP_REACH short of the open fingertips: about where the fingertips meet once
# closed (closing lifts them), so in a vertical approach the open fingertips go TCP_TIP_REACH below z_G.
TCP_TIP_REACH = 0.015
TCP_OFFSET = OPEN_TIP_DEPTH - TCP_TIP_REACH  # gripper_link -> grasp_frame along x
TCP_FRAME = "grasp_frame"
PALM_MASS = 1.9
FINGER_LINK_MASS = 0.06
FINGERS = ("a", "b", "c")


@dataclass(frozen=True)
class FingerJoints:
    """Joint names of one finger (spread is empty for finger A, which does not rotate)."""

    spread: str
    proximal: str
    distal: str


FINGER_JOINTS: dict[str, FingerJoints] = {
    f: FingerJoints(f"finger_{f}_spread_joint" if f != "a" else "", f"finger_{f}_proximal_joint",
                    f"finger_{f}_distal_joint")
    for f in FINGERS
}
GRIPPER_JOINTS: tuple[str, ...] = tuple(
    n for f in FINGERS for n in (FINGER_JOINTS[f].spread, FINGER_JOINTS[f].proximal, FINGER_JOINTS[f].distal) if n
)


def _inertial(mass: float, box: tuple[float, float, float], xyz: str = "0 0 0") -> str:
    x, y, z = box
    ixx, iyy, izz = (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12)
    return (f'<inertial><origin xyz="{xyz}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>')


def _box_link(name: str, mass: float, box: tuple[float, float, float], xyz: str, rgba: str,
              collide: bool = True) -> str:
    geom = f'<geometry><box size="{box[0]} {box[1]} {box[2]}"/></geometry>'
    col = f'<collision><origin xyz="{xyz}"/>{geom}</collision>' if collide else ""
    return (f'<link name="{name}">{_inertial(mass, box, xyz)}'
            f'<visual><origin xyz="{xyz}"/>{geom}<material name="{name}_m"><color rgba="{rgba}"/></material>'
            f'</visual>{col}</link>')


def _cyl_x_link(name: str, mass: float, radius: float, length: float, rgba: str) -> str:
    geom = f'<geometry><cylinder radius="{radius}" length="{length}"/></geometry>'
    origin = f'<origin xyz="{length / 2} 0 0" rpy="0 {math.pi / 2} 0"/>'
    return (f'<link name="{name}">{_inertial(mass, (length, 2 * radius, 2 * radius), f"{length / 2} 0 0")}'
            f'<visual>{origin}{geom}<material name="{name}_m"><color rgba="{rgba}"/></material></visual>'
            f'<collision>{origin}{geom}</collision></link>')


def _frame_link(name: str) -> str:
    return f'<link name="{name}">{_inertial(0.001, (0.01, 0.01, 0.01))}</link>'


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, rpy: str = "0 0 0", axis: str = "",
           limits: tuple[float, float, float, float] | None = None) -> str:
    out = f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    out += f'<origin xyz="{xyz}" rpy="{rpy}"/>'
    if axis:
        out += f'<axis xyz="{axis}"/>'
    if limits:
        lo, hi, effort, vel = limits
        out += f'<limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="{vel}"/>'
        out += '<dynamics damping="0.0" friction="0.0"/>'
    return out + "</joint>"


def urdf(include_head: bool = True) -> str:
    """The robot's URDF as a string. `include_head=False` leaves out the head/camera frames (faster physics)."""
    grey, dark, white = "0.6 0.6 0.65 1", "0.2 0.2 0.22 1", "0.9 0.9 0.9 1"
    parts = ['<?xml version="1.0"?>', '<robot name="fetch_cassl">']
    parts.append(_box_link("base_link", 50.0, (0.5, 0.5, 0.36), "0 0 0.18", white))
    parts.append(_box_link("torso_lift_link", 10.0, (0.2, 0.3, 0.6), "-0.05 0 0.3", white))
    parts.append(_joint("torso_lift_joint", "fixed", "base_link", "torso_lift_link",
                        f"-0.086875 0 {0.37743 + TORSO_LIFT}"))
    if include_head:
        parts.append(_box_link("head_pan_link", 1.0, (0.2, 0.25, 0.05), "0.05 0 0.02", white, collide=False))
        parts.append(_joint("head_pan_joint", "fixed", "torso_lift_link", "head_pan_link", "0.053125 0 0.603001",
                            f"0 0 {HEAD_PAN}"))
        parts.append(_box_link("head_tilt_link", 1.0, (0.1, 0.25, 0.08), "0.02 0 0.02", dark, collide=False))
        parts.append(_joint("head_tilt_joint", "fixed", "head_pan_link", "head_tilt_link", "0.14253 0 0.057999",
                            f"0 {HEAD_TILT} 0"))
        frames = (("head_camera_link", "head_tilt_link", "0.055 0 0.0225", "0 0 0"),
                  ("head_camera_rgb_frame", "head_camera_link", "0 0.02 0", "0 0 0"),
                  ("head_camera_rgb_optical_frame", "head_camera_rgb_frame", "0 0 0",
                   f"{-math.pi / 2} 0 {-math.pi / 2}"),
                  ("head_camera_depth_frame", "head_camera_link", "0 0.045 0", "0 0 0"),
                  ("head_camera_depth_optical_frame", "head_camera_depth_frame", "0 0 0",
                   f"{-math.pi / 2} 0 {-math.pi / 2}"))
        for child, parent, xyz, rpy in frames:
            parts.append(_frame_link(child))
            parts.append(_joint(child.replace("_link", "") + "_joint", "fixed", parent, child, xyz, rpy))
    parent = "torso_lift_link"
    for i, (joint, link) in enumerate(zip(ARM_JOINTS, _ARM_LINKS)):
        radius, length = _ARM_SHAPES[i]
        parts.append(_cyl_x_link(link, _ARM_MASS[i], radius, length, grey if i % 2 else dark))
        xyz = " ".join(str(v) for v in _ARM_ORIGINS[i])
        parts.append(_joint(joint, "revolute", parent, link, xyz, axis=_ARM_AXES[i],
                            limits=(ARM_LOWER[i], ARM_UPPER[i], ARM_EFFORT[i], ARM_VELOCITY[i])))
        parent = link
    parts.append(_gripper_urdf(parent))
    parts.append("</robot>")
    return "\n".join(parts)


def _gripper_urdf(parent: str) -> str:
    dark, pad = "0.15 0.15 0.15 1", "0.3 0.3 0.3 1"
    out = [_box_link("gripper_link", PALM_MASS, PALM_SIZE, f"{PALM_SIZE[0] / 2} 0 0", dark),
           _joint("gripper_axis", "fixed", parent, "gripper_link", f"{GRIPPER_AXIS_OFFSET} 0 0"),
           _frame_link(TCP_FRAME),
           _joint("grasp_frame_joint", "fixed", "gripper_link", TCP_FRAME, f"{TCP_OFFSET} 0 0")]
    for f in FINGERS:
        names = FINGER_JOINTS[f]
        y = FINGER_Y if f == "a" else -FINGER_Y
        z = {"a": 0.0, "b": FINGER_Z, "c": -FINGER_Z}[f]
        curl_axis = "0 0 -1" if f == "a" else "0 0 1"  # positive angle closes towards the palm centre
        knuckle_parent = "gripper_link"
        knuckle_xyz = f"{PALM_DEPTH} {y} {z}"
        if names.spread:
            base = f"finger_{f}_base_link"
            out.append(_frame_link(base))
            spread_axis = "1 0 0" if f == "b" else "-1 0 0"  # positive angle spreads B and C apart (wide)
            out.append(_joint(names.spread, "revolute", "gripper_link", base, knuckle_xyz, axis=spread_axis,
                              limits=(SPREAD_RANGE[0], SPREAD_RANGE[1], 20.0, 2.0)))
            knuckle_parent, knuckle_xyz = base, "0 0 0"
        prox, dist = f"finger_{f}_proximal_link", f"finger_{f}_distal_link"
        out.append(_box_link(prox, FINGER_LINK_MASS, PROXIMAL, f"{PROXIMAL[0] / 2} 0 0", pad))
        out.append(_joint(names.proximal, "revolute", knuckle_parent, prox, knuckle_xyz, axis=curl_axis,
                          limits=(PROXIMAL_RANGE[0], PROXIMAL_RANGE[1], 20.0, 3.0)))
        out.append(_box_link(dist, FINGER_LINK_MASS, DISTAL, f"{DISTAL[0] / 2} 0 0", pad))
        out.append(_joint(names.distal, "revolute", prox, dist, f"{PROXIMAL[0]} 0 0", axis=curl_axis,
                          limits=(DISTAL_RANGE[0], DISTAL_RANGE[1], 20.0, 3.0)))
    return "\n".join(out)


def _transform(xyz: tuple[float, float, float], rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 transform of a URDF origin (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    (cr, sr), (cp, sp), (cy, sy) = ((math.cos(a), math.sin(a)) for a in rpy)
    t = np.eye(4)
    t[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    t[:3, 3] = xyz
    return t


def camera_pose() -> tuple[np.ndarray, np.ndarray]:
    """Position and 3x3 rotation of head_camera_rgb_optical_frame in base_link (the head is fixed)."""
    chain = (_transform((-0.086875, 0.0, 0.37743 + TORSO_LIFT)),
             _transform((0.053125, 0.0, 0.603001), (0.0, 0.0, HEAD_PAN)),
             _transform((0.14253, 0.0, 0.057999), (0.0, HEAD_TILT, 0.0)),
             _transform((0.055, 0.0, 0.0225)),
             _transform((0.0, 0.02, 0.0)),
             _transform((0.0, 0.0, 0.0), (-math.pi / 2, 0.0, -math.pi / 2)))
    t = np.linalg.multi_dot(chain)
    return t[:3, 3], t[:3, :3]


def write_urdf(path: str | Path, include_head: bool = True) -> Path:
    """Write the URDF to `path` and return it."""
    path = Path(path)
    path.write_text(urdf(include_head))
    return path


def wrap_to_limits(q: list[float] | tuple[float, ...], clamp: bool = False) -> list[float] | None:
    """Wrap continuous joints into [-pi, pi]; a joint outside its limits gives None (or, with clamp, the limit)."""
    out = []
    for value, lo, hi, cont in zip(q, ARM_LOWER, ARM_UPPER, ARM_CONTINUOUS):
        if cont:
            value = (value + math.pi) % (2 * math.pi) - math.pi
        if not clamp and not lo - 1e-6 <= value <= hi + 1e-6:
            return None
        out.append(min(max(value, lo), hi))
    return out
