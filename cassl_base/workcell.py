"""The workcell in front of the robot: the table, the area where objects are placed and grasped, and the
eight canonical orientations of the canonical-placement protocol (ROS-free; base_link, metres).

The sim builds this table; on a real robot, measure yours and set the planner's table parameters (the
perception fits the table's height itself)."""

from __future__ import annotations

import math

TABLE_HEIGHT = 0.70  # top surface z in base_link [m]
TABLE_CENTER = (0.85, 0.0)
TABLE_SIZE = (0.8, 1.2, 0.05)  # top slab x, y, thickness
WORKSPACE = ((0.58, 0.68), (-0.10, 0.10))  # x, y ranges where objects are placed [m]
COMPASS = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")  # canonical yaw k * -45 deg (clockwise from above)


def canonical_yaw(name_or_index: str | int) -> float:
    """Yaw [rad] of one of the 8 canonical orientations ('N', 'NE', ... or 0..7), clockwise from above."""
    k = COMPASS.index(name_or_index) if isinstance(name_or_index, str) else int(name_or_index)
    if not 0 <= k < 8:
        raise ValueError(f"canonical orientation index {k} outside 0..7")
    return -k * math.pi / 4
