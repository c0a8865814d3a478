"""The sim's scene service: /sim/scene (place, clear, reset) and the same as `placement`, the trial's placement
step (which a person answers on a real robot), over the shared world."""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Pose
from rclpy.node import Node

from cassl_base.ros_time import time_msg
from cassl_msgs.srv import SceneCommand
from cassl_sim import objects
from cassl_sim.handlers.shared_world import SharedWorld
from cassl_sim.world import TIMESTEP


class SceneService:
    """`placement` always; /sim/scene, the sim's truth, only with the sim's own services."""

    def __init__(self, node: Node, shared: SharedWorld, group, sim_services: bool) -> None:
        self.shared = shared
        self.scene_srv = node.create_service(SceneCommand, "sim/scene", self._scene, callback_group=group) \
            if sim_services else None
        self.placement_srv = node.create_service(SceneCommand, "placement", self._scene, callback_group=group)

    def _scene(self, request, response):
        def change() -> None:  # on the simulation thread, under the lock
            # a change takes a tick: every frame of the old scene is stamped before it
            self.shared.world.time += TIMESTEP
            if request.command == SceneCommand.Request.PLACE:
                self._place(request, response)
            elif request.command == SceneCommand.Request.CLEAR:
                self.shared.world.clear_objects()
            elif request.command == SceneCommand.Request.RESET:
                self.shared.world.reset()
            else:
                raise ValueError(f"unknown command {request.command} (0 place, 1 clear, 2 reset)")
            self.shared.noise_seed, self.shared.frame_index = request.seed, 0
            # a placement's first frame follows at once; a reset's would be wasted (a trial places at once), and
            # a PLACE of no object (a query) changes nothing to see
            self.shared.scene_changed = request.command == SceneCommand.Request.PLACE and bool(request.object_ids)
            response.stamp = time_msg(self.shared.world.time)
            for key, placed in self.shared.world.objects.items():
                pos, orn = self.shared.world.object_pose(placed)
                pose = Pose()
                pose.position.x, pose.position.y, pose.position.z = pos
                pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = orn
                response.object_ids.append(key)
                response.poses.append(pose)

        try:
            self.shared.on_sim_thread(change)
            response.success, response.message = True, "ok"
        except (KeyError, ValueError) as exc:
            response.success, response.message = False, str(exc).strip("'\"")
            response.object_ids, response.poses = [], []
        return response

    def _place(self, request, response) -> None:
        """Put exactly `object_ids` on the table (what was on it is removed), seeded by the request: a PLACE
        sent again after a lost answer gives the same scene, not a second copy. A PLACE of no object
        changes nothing (it answers with the scene)."""
        specs = [objects.get(object_id) for object_id in request.object_ids]
        if request.poses and len(request.poses) != len(specs):
            raise ValueError(f"{len(request.poses)} poses for {len(specs)} objects")
        for pose in request.poses:
            values = [pose.position.x, pose.position.y, pose.orientation.x, pose.orientation.y, pose.orientation.z,
                      pose.orientation.w]
            if not all(math.isfinite(v) for v in values) or abs(np.linalg.norm(values[2:]) - 1) > 1e-3:
                raise ValueError("poses need finite positions and unit quaternions")
        if specs:
            self.shared.world.clear_objects()
        self.shared.world.rng = np.random.default_rng(request.seed)
        for k, spec in enumerate(specs):
            if request.poses:
                pose = request.poses[k]
                o = pose.orientation
                self.shared.world.place(spec, pose.position.x, pose.position.y, orientation=(o.x, o.y, o.z, o.w))
            else:
                self.shared.world.place(spec)
