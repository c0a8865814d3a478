"""PolicyClient: the policy server every robot shares: /policy/get_grasp for a trial's controls and patch,
/policy/load for the model that answers."""

from __future__ import annotations

from pathlib import Path

from rclpy.callback_groups import CallbackGroup
from rclpy.node import Node

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator.answers import decision_of, grasp_request
from cassl.orchestrator.calls import Caller
from cassl.orchestrator.failures import TrialFailed
from cassl.orchestrator.trial import Decision, Seen
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import GetGraspPolicy, LoadPolicy


class PolicyClient:
    """Asks the shared policy server for grasps and loads its models."""

    def __init__(self, node: Node, group: CallbackGroup, calls: Caller, timeout: float) -> None:
        self.calls, self.timeout = calls, timeout
        self.policy = node.create_client(GetGraspPolicy, "/policy/get_grasp", callback_group=group)
        self.load = node.create_client(LoadPolicy, "/policy/load", callback_group=group)

    def ready(self) -> dict[str, bool]:
        return {"/policy/get_grasp": self.policy.service_is_ready(), "/policy/load": self.load.service_is_ready()}

    def load_policy(self, checkpoint: Path) -> None:
        request = LoadPolicy.Request(checkpoint=str(Path(checkpoint).resolve()))
        response = self.calls.service(self.load, request, self.timeout)
        if not response.success:
            raise RuntimeError(f"policy_server could not load {checkpoint}: {response.message}")

    def choose(self, trial: PlannedTrial, sampling: Sampling, seen: Seen) -> Decision:
        response = self.calls.service(self.policy, grasp_request(trial, sampling, seen), self.timeout)
        if not response.success:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"policy: {response.message}")
        return decision_of(response)
