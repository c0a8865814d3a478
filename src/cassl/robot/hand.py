"""The Robotiq-3-finger-like hand's command space: its modes, their finger spread, the grip force range (ROS-free).

Three fingers: A on one side of the palm, B and C opposite on a spread axis. The mode sets the spread of B and
C (pinch: converging so their tips meet A's in a fingertip pinch; basic: parallel; wide: diverging for large
or long objects), as the real hand's operation modes do; the grip force is the squeeze across the object.
The sim's control model of the hand is cassl_sim.gripper.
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
