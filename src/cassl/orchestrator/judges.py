"""The judges of a trial after the lift, each a `held(placed, seen) -> (held, why not)`: `scene`, the sim's truth
(did the object rise: sim_world /sim/scene), or `sensed`, what a real robot senses (cassl_base.judge: the hand's
status and the depth where the object stood, both published after the lift's result came)."""

from __future__ import annotations

from collections.abc import Callable

from geometry_msgs.msg import Pose
from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from cassl.orchestrator.answers import risen, sensed
from cassl.orchestrator.calls import Caller
from cassl.orchestrator.failures import NodeTimeout, TrialFailed
from cassl.orchestrator.scene_client import SceneClient
from cassl.orchestrator.sensors import Sensors
from cassl.orchestrator.trial import Seen
from cassl_base.image_conversion import depth_metres
from cassl_base.judge import JudgeConfig
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import SceneCommand

JUDGES = ("scene", "sensed")


class SceneJudge:
    """Held: the object rose at least half the lift (a PLACE of no object answers with the poses of what is
    there)."""

    def __init__(self, node: Node, namespace: str, group: CallbackGroup, calls: Caller, timeout: float) -> None:
        self.namespace, self.calls, self.timeout = namespace, calls, timeout
        self.scene = node.create_client(SceneCommand, f"{namespace}/sim/scene", callback_group=group)

    def ready(self) -> dict[str, bool]:
        return {f"{self.namespace}/sim/scene": self.scene.service_is_ready()}

    def held(self, placed: Pose, seen: Seen) -> tuple[bool, str]:
        scene = self.calls.service(self.scene, SceneCommand.Request(command=SceneCommand.Request.PLACE),
                                   self.timeout)
        if not scene.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"sim scene: {scene.message}")
        return risen(placed, list(scene.poses))


class SensedJudge:
    """Held: a finger the hand's status calls stopped on something, and the object's place on the table reads
    another depth, in messages published after the last motion's result (`moved()`, wall ns)."""

    def __init__(self, namespace: str, sensors: Sensors, scene: SceneClient, moved: Callable[[], int],
                 hand_timeout: float, frame_timeout: float, config: JudgeConfig) -> None:
        self.namespace, self.sensors, self.scene, self.moved = namespace, sensors, scene, moved
        self.hand_timeout, self.frame_timeout, self.config = hand_timeout, frame_timeout, config

    def ready(self) -> dict[str, bool]:
        return {}

    def held(self, placed: Pose, seen: Seen) -> tuple[bool, str]:
        moved = self.moved()
        status = self.sensors.hand_status_published_after(moved, self.hand_timeout)
        after = self.sensors.depth_published_after(moved, self.frame_timeout)
        if status is None or after is None:
            raise NodeTimeout(f"no {self.namespace}/gripper/status or depth frame after the lift within "
                              f"{max(self.hand_timeout, self.frame_timeout):g} s")
        verdict = sensed(status, seen, depth_metres(after), self.scene.camera(), self.config)
        return verdict.success, f"object lost during lift: {verdict.detail}"
