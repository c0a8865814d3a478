"""The Robotiq-3-finger-like hand's command space: its modes, their finger spread, the grip force range (ROS-free).

Three fingers: A on one side of the palm, B and C opposite on a spread axis. The mode sets the spread of B and
C (pinch: converging so their tips meet A's in a fingertip pinch; basic: parallel; wide: diverging for large
or long objects), as the real hand's operation modes do; the grip force is the squeeze across the object.
The sim's control model of the hand is cassl_sim.gripper. Below: the same hand in the terms of a Robotiq
3-finger driver (its grasping-mode numbers, GripperCommand's normalised position and effort).
"""

from __future__ import annotations

import math

MODE_PINCH, MODE_BASIC, MODE_WIDE = 0, 1, 2
MODE_NAMES = {MODE_PINCH: "pinch", MODE_BASIC: "basic", MODE_WIDE: "wide"}
SPREAD = {MODE_PINCH: -0.30, MODE_BASIC: 0.0, MODE_WIDE: 0.22}  # rad, B and C (positive: apart)
FORCE_RANGE = (15.0, 60.0)  # N


def validate_command(mode: int, force: float) -> str:
    """Return an error message for an invalid mode/force, or '' when the command is valid."""
    if mode not in MODE_NAMES:
        return f"unknown mode {mode!r} (0 pinch, 1 basic, 2 wide)"
    if not isinstance(force, (int, float)) or math.isnan(force) or not FORCE_RANGE[0] <= force <= FORCE_RANGE[1]:
        return f"force {force!r} N outside {FORCE_RANGE[0]:g}..{FORCE_RANGE[1]:g} N"
    return ""


# The hand as a Robotiq 3-finger driver speaks it (robotiq_3f_interfaces, PeterMitrano/ros2_robotiq_3f_gripper):
# GraspingMode numbers, and control_msgs/GripperCommand's position and max_effort normalised to 0..1 (0 open,
# 1 closed; 0 the least grip force, 1 the most).
ROBOTIQ_MODES = {MODE_BASIC: 0, MODE_PINCH: 1, MODE_WIDE: 2}  # our mode -> GraspingMode.mode
MODES_OF_ROBOTIQ = {robotiq: mode for mode, robotiq in ROBOTIQ_MODES.items()}
OPEN_POSITION, CLOSED_POSITION = 0.0, 1.0


def effort_of(force: float) -> float:
    """A grip force [N] in FORCE_RANGE as GripperCommand's normalised max_effort."""
    return (force - FORCE_RANGE[0]) / (FORCE_RANGE[1] - FORCE_RANGE[0])


def force_of(effort: float) -> float:
    """GripperCommand's normalised max_effort as a grip force [N]."""
    return FORCE_RANGE[0] + effort * (FORCE_RANGE[1] - FORCE_RANGE[0])


def validate_gripper_command(position: float, effort: float) -> str:
    """An error message for a GripperCommand this hand cannot do, or '': it opens fully (position 0) or closes
    on what it meets (position 1), with max_effort in 0..1."""
    if not (math.isfinite(position) and position in (OPEN_POSITION, CLOSED_POSITION)):
        return f"position {position!r}: this hand opens (0) or closes on what it meets (1), nothing between"
    if not (math.isfinite(effort) and 0.0 <= effort <= 1.0):
        return f"max_effort {effort!r} outside 0..1 (normalised grip force)"
    return ""
