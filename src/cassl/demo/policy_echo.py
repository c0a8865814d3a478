"""A policy service stand-in for the backbone demo: it checks each request and echoes it back as a trial.

Serves cassl_msgs/srv/GetGraspPolicy on `policy/get_grasp`. Each valid request is answered with the
detection's bounding-box centre as the patch and the `controls` parameter as fixed controls, and the
answer is published as a cassl_msgs/msg/GraspTrial on `/cassl/trials` (with the RGB crop of the request),
so that a recorder downstream sees the same records the real orchestrator will write.
"""

from __future__ import annotations

import math

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from cassl_base.codes import TRIALS_TOPIC
from cassl_base.errors import ConfigError
from cassl_base.image_conversion import from_image_msg, to_image_msg
from cassl_msgs.msg import GraspControls, GraspTrial
from cassl_msgs.srv import GetGraspPolicy

# transient local: a recorder whose subscription is matched after the first answers still gets them (the demo
# calls the service as soon as it is up, before discovery has necessarily paired the echo with the recorder)
TRIAL_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PolicyEcho(Node):
    """Answers GetGraspPolicy with fixed controls and publishes each answer as a GraspTrial."""

    def __init__(self, **kwargs) -> None:
        super().__init__("policy_echo", **kwargs)
        self.session = str(self.declare_parameter("session", "demo").value)
        values = list(self.declare_parameter("controls", [0.0, 0.0, 0.0, 0.5, 1.0, 30.0]).value)
        if len(values) != 6 or not all(math.isfinite(v) for v in values):
            raise ConfigError("parameter 'controls' must be 6 finite numbers: theta alpha beta height mode force")
        self.controls = GraspControls(
            theta=values[0], alpha=values[1], beta=values[2], height=values[3], mode=int(values[4]), force=values[5],
            bins=[GraspControls.BIN_NONE] * 6,
        )
        self.trials = self.create_publisher(GraspTrial, TRIALS_TOPIC, TRIAL_QOS)
        self.service = self.create_service(GetGraspPolicy, "policy/get_grasp", self.answer)
        self.next_trial = 0

    def answer(self, request: GetGraspPolicy.Request, response: GetGraspPolicy.Response) -> GetGraspPolicy.Response:
        """Validate the request, answer it and publish the trial record."""
        try:
            image = from_image_msg(request.image, "rgb8")
        except ValueError as exc:
            response.success, response.message = False, f"bad image: {exc}"
            return response
        box = request.object.bbox
        if box.width == 0 or box.height == 0 or box.x_offset + box.width > image.shape[1] \
                or box.y_offset + box.height > image.shape[0]:
            response.success, response.message = False, "bounding box is empty or outside the image"
            return response
        response.success = True
        response.controls = self.controls
        response.sampling_rules = [GraspTrial.RULE_FIXED] * 6
        response.patch_x = box.x_offset + box.width // 2
        response.patch_y = box.y_offset + box.height // 2
        response.model_id = "echo"
        self.publish_trial(request, response, image)
        return response

    def publish_trial(self, request: GetGraspPolicy.Request, response: GetGraspPolicy.Response, image) -> None:
        box = request.object.bbox
        trial = GraspTrial(
            session=self.session, trial_id=self.next_trial, phase=GraspTrial.PHASE_BASELINE, design_row=-1,
            seed=request.seed, detection=request.object, crop_roi=box, patch_x=response.patch_x,
            patch_y=response.patch_y, controls=response.controls, sampling_rules=response.sampling_rules,
            model_id=response.model_id, outcome=GraspTrial.OUTCOME_ERROR, failure_detail="echo: not executed",
        )
        trial.header.stamp = self.get_clock().now().to_msg()
        trial.header.frame_id = "base_link"
        crop = image[box.y_offset:box.y_offset + box.height, box.x_offset:box.x_offset + box.width]
        trial.object_crop = to_image_msg(crop, "rgb8", request.image.header.frame_id, request.image.header.stamp)
        self.trials.publish(trial)
        self.next_trial += 1
