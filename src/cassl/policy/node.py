"""The policy server node: cassl_msgs/srv/GetGraspPolicy on `policy/get_grasp`, LoadPolicy on `policy/load`.

A thin rclpy wrapper over cassl.policy.service_core. Parameters: checkpoint (path, "" for none: then only
MODE_RANDOM answers), n_patches, patch_scale, epsilon_post, epsilon_pre, device, torch_threads. A bad
request is answered with success=false and the reason in `message`; the node keeps serving. A failed
LoadPolicy keeps the current model.
"""

from __future__ import annotations

import torch
from rclpy.node import Node

from cassl.policy.service_core import PolicyCore, PolicyRequestError, response_of
from cassl_base.errors import ConfigError
from cassl_learner.checkpoints import CheckpointError
from cassl_msgs.srv import GetGraspPolicy, LoadPolicy


class PolicyServerNode(Node):
    """Answers grasp-policy requests from the current checkpoint; switches checkpoints on request."""

    single_threaded = True  # every callback in the default group, one at a time: one thread serves them as well

    def __init__(self, **kwargs) -> None:
        super().__init__("policy_server", **kwargs)
        checkpoint = str(self.declare_parameter("checkpoint", "").value)
        threads = int(self.declare_parameter("torch_threads", 2).value)
        try:
            self.core = PolicyCore(
                n_patches=int(self.declare_parameter("n_patches", 150).value),
                patch_scale=float(self.declare_parameter("patch_scale", 1.0).value),
                epsilon_post=float(self.declare_parameter("epsilon_post", 0.15).value),
                epsilon_pre=float(self.declare_parameter("epsilon_pre", 0.7).value),
                device=str(self.declare_parameter("device", "cpu").value),
            )
            if threads < 1:
                raise ValueError(f"torch_threads must be at least 1, got {threads}")
            torch.set_num_threads(threads)
            if checkpoint:
                self.get_logger().info(f"loaded {self.core.load(checkpoint)}")
        except ValueError as e:  # a bad parameter, or a CheckpointError for the start checkpoint
            raise ConfigError(str(e)) from None
        self.grasp_service = self.create_service(GetGraspPolicy, "policy/get_grasp", self.get_grasp)
        self.load_service = self.create_service(LoadPolicy, "policy/load", self.load)

    def get_grasp(self, request: GetGraspPolicy.Request, response: GetGraspPolicy.Response) -> GetGraspPolicy.Response:
        """Answer one request, or explain why not."""
        try:
            return response_of(self.core.answer(request))
        except PolicyRequestError as e:
            response.success, response.message = False, str(e)
            self.get_logger().warning(f"rejected request: {e}")
            return response

    def load(self, request: LoadPolicy.Request, response: LoadPolicy.Response) -> LoadPolicy.Response:
        """Switch to another checkpoint; on failure the current model stays."""
        try:
            response.model_id = self.core.load(request.checkpoint)
        except CheckpointError as e:
            response.success, response.message, response.model_id = False, str(e), self.core.model_id
            self.get_logger().warning(f"load failed, keeping {self.core.model_id or 'no model'}: {e}")
            return response
        response.success, response.message = True, f"loaded {response.model_id}"
        self.get_logger().info(response.message)
        return response

    def destroy_node(self) -> None:
        self.destroy_service(self.grasp_service)
        self.destroy_service(self.load_service)
        super().destroy_node()
