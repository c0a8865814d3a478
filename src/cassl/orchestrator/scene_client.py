"""SceneClient: what one robot's table holds and what its head camera sees: the placement step (sim_world, or
a person: `cassl placement`) SceneCommand RESET / PLACE, perception's /perception/learn_background on the first
trial and after a detection other than one object, and the first /perception/objects after a placement."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from cassl.orchestrator.answers import check_placed
from cassl.orchestrator.calls import Caller
from cassl.orchestrator.failures import TrialFailed
from cassl.orchestrator.sensors import Sensors
from cassl.orchestrator.trial import Seen
from cassl_base import description as rd
from cassl_base.camera import Intrinsics
from cassl_base.image_conversion import depth_metres
from cassl_base.ros_time import time_msg, to_seconds
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import LearnBackground, SceneCommand

STAMP_EPSILON = 1e-6  # s: a scene's first frame is stamped at its change's time or later


class SceneClient:
    """Resets and places one robot's scene (its nodes under `namespace`) and waits for perception's view of it."""

    def __init__(self, node: Node, namespace: str, group: CallbackGroup, calls: Caller, sensors: Sensors,
                 placement_timeout: float, learn_timeout: float, detection_timeout: float) -> None:
        self.namespace, self.calls, self.sensors = namespace, calls, sensors
        self.placement_timeout, self.learn_timeout = placement_timeout, learn_timeout
        self.detection_timeout = detection_timeout
        self.placement = node.create_client(SceneCommand, f"{namespace}/placement", callback_group=group)
        self.learn = node.create_client(LearnBackground, f"{namespace}/perception/learn_background",
                                        callback_group=group)
        self.camera_position, self.camera_rotation = rd.camera_pose()
        self.background_stale = True  # learned on the first trial, and again after a detection other than one object

    def ready(self) -> dict[str, bool]:
        ns = self.namespace
        return {f"{ns}/placement": self.placement.service_is_ready(),
                f"{ns}/perception/learn_background": self.learn.service_is_ready()}

    def reset(self) -> float:
        reset = self._place(SceneCommand.Request(command=SceneCommand.Request.RESET))
        reset_at = to_seconds(reset.stamp)
        if self.background_stale:  # perception learns the empty table from the reset's first frames: the same
            request = LearnBackground.Request(after=time_msg(reset_at - STAMP_EPSILON))  # frames wherever learned
            learned = self.calls.service(self.learn, request, self.learn_timeout)
            if not learned.success:
                raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"perception: {learned.message}")
            self.background_stale = False
        return reset_at

    def place(self, object_id: str, seed: int, pose: Pose | None) -> tuple[Pose | None, float]:
        request = SceneCommand.Request(command=SceneCommand.Request.PLACE, object_ids=[object_id], seed=seed,
                                       poses=[pose] if pose is not None else [])
        placed = self._place(request)  # the new scene's first frame may arrive before this answer
        return (placed.poses[0] if placed.poses else None), to_seconds(placed.stamp)

    def _place(self, request: SceneCommand.Request) -> SceneCommand.Response:
        """The placement step, answered by the sim or a person; an answer for other objects than asked is an
        error."""
        response = self.calls.service(self.placement, request, self.placement_timeout)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"placement: {response.message}")
        check_placed(list(request.object_ids), list(response.object_ids))
        return response

    def perceive(self, after: float) -> Seen:
        timeout = self.detection_timeout
        seen = self.sensors.detection_after(after - STAMP_EPSILON, timeout)
        self.background_stale = seen is None or len(seen[0].objects) != 1
        if seen is None:
            raise TrialFailed(GraspTrial.OUTCOME_NO_DETECTION, f"no object detected within {timeout:g} s")
        detections, rgb, depth = seen
        return Seen(detections, rgb, depth_metres(depth))

    def camera(self) -> tuple[Intrinsics, np.ndarray, np.ndarray]:
        info = self.sensors.info
        intr = Intrinsics() if info is None else Intrinsics(info.width, info.height, info.k[0], info.k[4],
                                                             info.k[2], info.k[5])
        return intr, self.camera_position, self.camera_rotation
