"""The sim's scene driver (ROS-free): place, clear and reset the physics' world's table, as SceneCommand asks
(the placement step a person does on a real robot, and the sim's truth of where the objects lie).
handlers/scene_service.py serves it as /sim/scene and `placement`; the in-process robot calls it directly."""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose

from cassl_msgs.srv import SceneCommand
from cassl_sim import objects
from cassl_sim.drivers.physics import Physics
from cassl_sim.world import TIMESTEP

PLACE, CLEAR, RESET = SceneCommand.Request.PLACE, SceneCommand.Request.CLEAR, SceneCommand.Request.RESET


def refusal(exc: KeyError | ValueError) -> str:
    """What a refused command says: the exception's text (a KeyError's without its quotes)."""
    return str(exc).strip("'\"")


class SceneDriver:
    """Changes what lies on the table and says where it lies."""

    def __init__(self, physics: Physics) -> None:
        self.physics = physics

    def command(self, command: int, object_ids=(), seed: int = 0, poses=()) -> tuple[float, list[str], list[Pose]]:
        """Run one SceneCommand: (the change's sim time, the ids and poses of what lies on the table then);
        KeyError for an unknown object, ValueError for a bad request."""
        def change():  # where the world is stepped, under the lock
            p = self.physics
            p.world.time += TIMESTEP  # a change takes a tick: every frame of the old scene is stamped before it
            if command == PLACE:
                self._place(list(object_ids), seed, list(poses))
            elif command == CLEAR:
                p.world.clear_objects()
            elif command == RESET:
                p.world.reset()
            else:
                raise ValueError(f"unknown command {command} (0 place, 1 clear, 2 reset)")
            p.noise_seed, p.frame_index = seed, 0
            # a placement's first frame follows at once; a reset's would be wasted (a trial places at once), and
            # a PLACE of no object (a query) changes nothing to see
            p.scene_changed = command == PLACE and bool(object_ids)
            ids, placed = [], []
            for key, obj in p.world.objects.items():
                pos, orn = p.world.object_pose(obj)
                pose = Pose()
                pose.position.x, pose.position.y, pose.position.z = pos
                pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = orn
                ids.append(key)
                placed.append(pose)
            return p.world.time, ids, placed

        return self.physics.on_sim_thread(change)

    def _place(self, object_ids: list[str], seed: int, poses: list[Pose]) -> None:
        """Put exactly `object_ids` on the table (what was on it is removed), seeded: a PLACE sent again after a
        lost answer gives the same scene, not a second copy. A PLACE of no object changes nothing (it answers
        with the scene)."""
        world = self.physics.world
        specs = [objects.get(object_id) for object_id in object_ids]
        if poses and len(poses) != len(specs):
            raise ValueError(f"{len(poses)} poses for {len(specs)} objects")
        for pose in poses:
            values = [pose.position.x, pose.position.y, pose.orientation.x, pose.orientation.y, pose.orientation.z,
                      pose.orientation.w]
            if not all(math.isfinite(v) for v in values) or abs(np.linalg.norm(values[2:]) - 1) > 1e-3:
                raise ValueError("poses need finite positions and unit quaternions")
        if specs:
            world.clear_objects()
        world.rng = np.random.default_rng(seed)
        for spec, pose in zip(specs, poses or [None] * len(specs)):
            if pose is None:
                world.place(spec)
            else:
                o = pose.orientation
                world.place(spec, pose.position.x, pose.position.y, orientation=(o.x, o.y, o.z, o.w))
