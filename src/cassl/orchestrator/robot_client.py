"""RobotClient: the trial's Robot over one robot's nodes in the graph, one part per interface (as
nav2_simple_commander puts verbs over actions; docs/orchestrator.md has the table of calls, timeouts and outcomes):

  reset, place, perceive, camera  scene_client.py: the placement step and perception
  choose                          policy_client.py: policy_server /policy/get_grasp (shared by every robot)
  plan, move                      arm_client.py: planner /planner/plan, arm_controller/follow_joint_trajectory
                                  (control_msgs) or guarded_move, which stops on contact
  set_mode, close                 hand_client.py: gripper/change_grasping_mode, gripper/gripper_cmd (control_msgs
                                  GripperCommand) and the hand's status published after it
  held                            judges.py: `scene`, the sim's truth, or `sensed`, what a real robot senses

A robot's topics, services and actions live under its namespace (`/robot_i`, or the root for a graph of one
robot); the policy server is shared. Every call has its timeout per try and the profile's retries; a node that
never answers raises NodeTimeout. The streams the parts wait on are kept by one Sensors (sensors.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from cassl.orchestrator.answers import arm_positions
from cassl.orchestrator.arm_client import ArmClient
from cassl.orchestrator.calls import Caller
from cassl.orchestrator.failures import NodeTimeout
from cassl.orchestrator.hand_client import HandClient
from cassl.orchestrator.judges import JUDGES, SceneJudge, SensedJudge
from cassl.orchestrator.policy_client import PolicyClient
from cassl.orchestrator.scene_client import STAMP_EPSILON, SceneClient
from cassl.orchestrator.sensors import Sensors
from cassl.orchestrator.trial import Seen
from cassl_base.judge import JudgeConfig
from cassl_planner.ik import ArmIK
from cassl_planner.joint_trajectory import Trajectory


@dataclass(frozen=True)
class Timeouts:
    """Seconds per try of each call (config/orchestrator.yaml); each is capped at the profile's trial timeout."""

    placement: float = 15.0  # not capped: a person may be placing
    learn_background: float = 15.0
    detection: float = 5.0
    policy: float = 10.0
    plan: float = 10.0
    arm: float = 30.0
    gripper: float = 10.0

    def capped(self, cap: float) -> "Timeouts":
        return Timeouts(**{k: v if k == "placement" else min(v, cap) for k, v in vars(self).items()})


class RobotClient:
    """The Robot of cassl.orchestrator.trial over one robot's nodes (under `namespace`); call from one worker
    thread while the node's executor spins elsewhere. Each verb of the trial is its part's method."""

    def __init__(self, node: Node, namespace: str, timeouts: Timeouts, calls: Caller, judge: str = "scene",
                 judge_config: JudgeConfig = JudgeConfig()) -> None:
        if judge not in JUDGES:
            raise ValueError(f"judge must be one of {', '.join(JUDGES)}, not {judge!r}")
        self.namespace, self.timeouts, self.calls = namespace, timeouts, calls  # one Caller for every part
        t, group = timeouts, ReentrantCallbackGroup()
        self.ik = ArmIK()
        self.sensors = Sensors()
        self.sensors.subscribe(node, namespace, group)
        self.scene = SceneClient(node, namespace, group, calls, self.sensors, t.placement, t.learn_background,
                                 t.detection)
        self.policy = PolicyClient(node, group, calls, t.policy)
        self.hand = HandClient(node, namespace, group, calls, self.sensors, t.gripper)
        self.arm = ArmClient(node, namespace, group, calls, self.hand, t.plan, t.arm)
        self.judge = SceneJudge(node, namespace, group, calls, t.placement) if judge == "scene" else \
            SensedJudge(namespace, self.sensors, self.scene, lambda: self.arm.moved, t.gripper, t.detection,
                        judge_config)
        self.reset, self.place, self.perceive = self.scene.reset, self.scene.place, self.scene.perceive
        self.camera, self.choose, self.load_policy = self.scene.camera, self.policy.choose, self.policy.load_policy
        self.move, self.set_mode, self.close = self.arm.move, self.hand.set_mode, self.hand.close
        self.held = self.judge.held

    def ready(self) -> dict[str, bool]:
        """Whether each service, action and stream this robot's trials use is up, by name."""
        ns, s = self.namespace, self.sensors
        return {**self.policy.ready(), **self.scene.ready(), **self.judge.ready(), **self.arm.ready(),
                **self.hand.ready(),
                f"{ns}/joint_states": s.joints is not None,
                f"{ns} camera_info": s.info is not None,
                f"{ns} camera images": bool(s.rgb) and bool(s.depth)}  # not only the small messages: over a
        # slow link (TLS between hosts) the images can start to flow seconds after everything else

    def streams_current(self) -> dict[str, bool]:
        """After a respawn: a camera frame, and perception's detections of a frame of the camera as it is now
        (until perception has seen one, the frames it keeps can be the old sim's, stamped later than the new
        sim's reset, and would be learned)."""
        return {"a camera frame": bool(self.sensors.rgb),
                "perception of the new frames": self.sensors.perception_current()}

    def forget(self) -> None:
        """After a respawn: forget the streams of before (a new sim's clock starts again) and learn the
        background again."""
        self.sensors.forget()
        self.scene.background_stale = True

    def clock(self) -> float:
        """The robot's clock: the newest stamp of its joint states and camera frames [s]."""
        return self.sensors.clock

    def plan(self, after: float, position: np.ndarray, quaternion: np.ndarray, seen: Seen, seed: int) -> Trajectory:
        """The arm's path from its joint state after the reset (cassl.orchestrator.trial.Robot.plan)."""
        start = self.sensors.joints_after(after - STAMP_EPSILON, self.timeouts.detection)
        if start is None:
            raise NodeTimeout(f"no {self.namespace}/joint_states after the reset within {self.timeouts.detection:g} s")
        return self.arm.plan(start, position, quaternion, seen, seed)

    def arm_after_close(self) -> np.ndarray:
        """The arm's joints in a state published after the close (cassl.orchestrator.trial.Robot)."""
        state = self.sensors.joints_published_after(self.hand.closed, self.timeouts.detection)
        if state is None:
            raise NodeTimeout(f"no {self.namespace}/joint_states after closing within {self.timeouts.detection:g} s")
        return arm_positions(state)
