"""The sim's scene service: /sim/scene (place, clear, reset) and the same as `placement`, the trial's placement
step (which a person answers on a real robot), over the scene driver (drivers/scene.py)."""

from __future__ import annotations

from rclpy.node import Node

from cassl_base.ros_time import time_msg
from cassl_msgs.srv import SceneCommand
from cassl_sim.drivers.scene import SceneDriver, refusal
from cassl_sim.handlers.shared_world import SharedWorld


class SceneService:
    """`placement` always; /sim/scene, the sim's truth, only with the sim's own services."""

    def __init__(self, node: Node, shared: SharedWorld, group, sim_services: bool) -> None:
        self.driver = SceneDriver(shared)
        self.scene_srv = node.create_service(SceneCommand, "sim/scene", self._scene, callback_group=group) \
            if sim_services else None
        self.placement_srv = node.create_service(SceneCommand, "placement", self._scene, callback_group=group)

    def _scene(self, request, response):
        try:
            stamp, ids, poses = self.driver.command(request.command, request.object_ids, request.seed, request.poses)
        except (KeyError, ValueError) as exc:
            response.success, response.message = False, refusal(exc)
            return response
        response.stamp, response.object_ids, response.poses = time_msg(stamp), ids, poses
        response.success, response.message = True, "ok"
        return response
