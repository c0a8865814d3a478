"""Collision world for planning: the arm against the table, the floor, box obstacles and the robot's own
base and torso, in a PyBullet DIRECT client that is never stepped (ROS-free).

Everything static is one multibody of fixed box links (rebuilt when the table or the obstacles change),
so a state costs one `resetJointStatesMultiDof`, one `getClosestPoints` against it and, when the elbow and
wrist are flexed enough for it, two link-pair queries for the hand folding back onto the upper arm. The
robot is loaded without the collision shapes of its base and torso (they never move; their boxes are part
of the static body instead). Obstacles have names; the hand (gripper_link and fingers) may touch the ones
listed in `ignore_hand` (a grasp's target), the rest of the arm may not. The hand is modelled open, in
basic mode (as before a grasp). The arm keeps `margin` from the environment but only `self_margin` from
the robot itself (HOME folds the arm within 2 cm of the torso). PyBullet frees a removed body's shapes only
when the world is reset, so every `REBUILD_AFTER` box shapes the world is loaded anew (the same answers).
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from cassl_base import description as rd
from cassl_base.hand import MODE_BASIC, SPREAD
from cassl_base.workcell import TABLE_CENTER, TABLE_HEIGHT, TABLE_SIZE
from cassl_planner.chain import chain_to

REBUILD_AFTER = 1000  # box shapes made (a few per obstacle change) before the world is loaded anew
STATIC_LINKS = ("base_link", "torso_lift_link")  # their collision boxes move into the static body
HAND_VS = ("shoulder_lift_link", "upperarm_roll_link")  # links the folded-back hand could hit
# The hand comes within 3 cm of those only with |elbow_flex| + |wrist_flex| >= 3.57 rad (150k uniform samples;
# never below 1.70 and 1.38 rad each): the pair queries run only above this, 0.57 rad lower.
FOLD_GATE = 3.0
FLOOR = 3.0  # m, half size of the floor slab


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in base_link: name, centre and half extents [m]."""

    name: str
    centre: tuple[float, float, float]
    half_extents: tuple[float, float, float]


def table_box(height: float = TABLE_HEIGHT, centre_xy=TABLE_CENTER, size=TABLE_SIZE) -> Box:
    """The table top as a box whose top face is at `height`."""
    half = (size[0] / 2, size[1] / 2, size[2] / 2)
    return Box("table", (float(centre_xy[0]), float(centre_xy[1]), height - half[2]), half)


def _robot_without_static_collisions() -> tuple[str, list[Box]]:
    """The robot URDF with the static links' collision shapes removed, and those shapes as boxes."""
    root = ET.fromstring(rd.urdf(include_head=False))
    boxes = []
    for link in root.iter("link"):
        name = link.get("name")
        if name not in STATIC_LINKS:
            continue
        frame_pos, frame_rot = chain_to(name).pose()
        for col in link.findall("collision"):
            size = [float(v) for v in col.find("geometry/box").get("size").split()]
            origin = col.find("origin")
            xyz = [float(v) for v in (origin.get("xyz") if origin is not None else "0 0 0").split()]
            centre = frame_pos + frame_rot @ np.array(xyz)  # the static links are not rotated
            boxes.append(Box(name, tuple(float(v) for v in centre), tuple(s / 2 for s in size)))
            link.remove(col)
    return ET.tostring(root, encoding="unicode"), boxes


class CollisionWorld:
    """Robot + static boxes; `free(q)` says whether arm configuration q keeps `margin` from all of them."""

    def __init__(self, table: Box | None = None, margin: float = 0.01, self_margin: float = 0.01) -> None:
        self.pb = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        self.margin = margin
        self.self_margin = self_margin
        self.urdf, self.robot_boxes = _robot_without_static_collisions()
        self.floor = Box("floor", (0.0, 0.0, -0.05), (FLOOR, FLOOR, 0.05))
        self.table = table or table_box()
        self.obstacles: list[Box] = []
        self.ignore_hand: set[str] = set()
        self._load()

    def _load(self) -> None:
        """An empty world with the robot (hand open) and the static body of the boxes."""
        self.pb.resetSimulation()
        self.shapes = 0  # box shapes made since
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "fetch_cassl_planning.urdf"
            path.write_text(self.urdf)
            self.robot = self.pb.loadURDF(str(path), useFixedBase=True)
        self.link: dict[str, int] = {"base_link": -1}
        joints: dict[str, int] = {}
        for i in range(self.pb.getNumJoints(self.robot)):
            info = self.pb.getJointInfo(self.robot, i)
            joints[info[1].decode()] = i
            self.link[info[12].decode()] = i
        self.arm = [joints[j] for j in rd.ARM_JOINTS]
        self._open_hand(joints)
        self.hand = {self.link["gripper_link"]} | {i for n, i in self.link.items() if n.startswith("finger_")}
        self.hand_pairs = [(self.link["gripper_link"], self.link[n]) for n in HAND_VS]
        self.static = -1
        self.static_names: list[str] = []
        self._rebuild()

    def _open_hand(self, joints: dict[str, int], mode: int = MODE_BASIC) -> None:
        """Fingers open, spread for `mode`, as the sim's gripper is before a grasp."""
        for fingers in rd.FINGER_JOINTS.values():
            if fingers.spread:
                self.pb.resetJointState(self.robot, joints[fingers.spread], SPREAD[mode])
            self.pb.resetJointState(self.robot, joints[fingers.proximal], rd.FINGER_OPEN)
            self.pb.resetJointState(self.robot, joints[fingers.distal], 0.0)

    def _rebuild(self) -> None:
        pb = self.pb
        boxes = [self.floor, *self.robot_boxes, self.table, *self.obstacles]
        if self.shapes + len(boxes) > REBUILD_AFTER:
            self._load()
            return
        if self.static >= 0:
            pb.removeBody(self.static)
        self.shapes += len(boxes)
        self.static_names = [b.name for b in boxes]
        shapes = [pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(b.half_extents)) for b in boxes]
        n = len(boxes)
        self.static = pb.createMultiBody(
            0, -1, -1, [0, 0, 0], linkMasses=[0] * n, linkCollisionShapeIndices=shapes,
            linkVisualShapeIndices=[-1] * n, linkPositions=[list(b.centre) for b in boxes],
            linkOrientations=[[0, 0, 0, 1]] * n, linkInertialFramePositions=[[0, 0, 0]] * n,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * n, linkParentIndices=[0] * n,
            linkJointTypes=[pb.JOINT_FIXED] * n, linkJointAxis=[[0, 0, 1]] * n)

    def set_table(self, table: Box) -> None:
        """Replace the table box (e.g. at the height perception measured)."""
        self.table = table
        self._rebuild()

    def set_obstacles(self, boxes: list[Box], ignore_hand=frozenset()) -> None:
        """Replace the obstacles; the hand may touch those named in `ignore_hand`."""
        names = [b.name for b in boxes]
        if len(set(names)) != len(names) or {"floor", "table", *STATIC_LINKS} & set(names):
            raise ValueError(f"obstacle names must be unique and not reserved: {names}")
        self.obstacles = list(boxes)
        self.ignore_hand = set(ignore_hand)
        self._rebuild()

    def set_arm(self, q) -> None:
        self.pb.resetJointStatesMultiDof(self.robot, self.arm, [[float(v)] for v in q])

    def contacts(self, q, margin: float | None = None) -> list[str]:
        """What arm configuration q comes within `margin` of (static box names, sorted) or within
        min(margin, self_margin) of its own base, torso or upper arm ('self')."""
        margin = self.margin if margin is None else margin
        self_margin = min(margin, self.self_margin)
        pb, robot = self.pb, self.robot
        self.set_arm(q)
        found = set()
        for p in pb.getClosestPoints(robot, self.static, margin):
            name = self.static_names[p[4]]
            if name in STATIC_LINKS:
                if p[8] < self_margin:
                    found.add("self")
            elif not (p[3] in self.hand and name in self.ignore_hand):
                found.add(name)
        if abs(q[3]) + abs(q[5]) > FOLD_GATE and any(
                pb.getClosestPoints(robot, robot, self_margin, linkIndexA=a, linkIndexB=b) for a, b in self.hand_pairs):
            found.add("self")
        return sorted(found)

    def free(self, q, margin: float | None = None) -> bool:
        """Whether q keeps `margin` (the world's by default) from everything (self_margin from itself)."""
        return not self.contacts(q, margin)

    def segment_free(self, a, b, step: float, margin: float | None = None) -> bool:
        """Whether the straight joint-space segment a -> b is free, checked every `step` rad (max-norm)."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        return all(self.free(a + (b - a) * k / n, margin) for k in range(n + 1))

    def close(self) -> None:
        self.pb.disconnect()
