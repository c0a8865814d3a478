"""The simulated robot in one process, without ROS: the trial's Robot (cassl.orchestrator.trial) over the sim's
drivers (drivers/: arm, hand, head camera, scene, the physics stepped by the caller) and the cores the graph's
nodes wrap: perception (background subtraction), the planner (OMPL EST), the policy. Each verb asks what the
graph's client asks of a node and reads the answer the same way (cassl.orchestrator.answers), so a trial here
is the graph's trial, field by field (`cassl bag diff`); the graph's node parameters are its settings.

Where the graph waits on streams, this robot renders what they would carry: the reset's first frames for the
background, the placement's first frames for the detections (the graph waits `timeout_detection` s of camera
frames for one with an object: here as many frames as the camera makes in that time). Only the `scene` judge
(the sim's truth): the sensed one needs a real robot's senses.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator import answers, records
from cassl.orchestrator.failures import TrialFailed
from cassl.orchestrator.trial import Decision, Moved, Seen
from cassl.perception.background import ForegroundConfig
from cassl.perception.detection import DetectionConfig
from cassl.perception.messages import detected_objects
from cassl.perception.pipeline import Perception
from cassl.policy.service_core import PolicyCore, PolicyRequestError, response_of
from cassl_base import description as rd
from cassl_base.camera import Camera, Intrinsics
from cassl_base.hand import force_of
from cassl_base.image_conversion import depth_metres, from_image_msg, to_image_msg
from cassl_base.ros_time import time_msg
from cassl_msgs.msg import GraspTrial
from cassl_msgs.srv import PlanArm
from cassl_planner.core import PlannerCore
from cassl_planner.ik import ArmIK
from cassl_planner.joint_trajectory import Trajectory, trajectory_msg
from cassl_planner.requests import PlannerConfig
from cassl_planner.service import PlanService
from cassl_sim.drivers.arm import CANCELED, COLLISION, DONE, TRACKING, ArmDriver
from cassl_sim.drivers.hand import HandDriver
from cassl_sim.drivers.head_camera import CameraDriver
from cassl_sim.drivers.physics import SteppedPhysics
from cassl_sim.drivers.scene import PLACE, RESET, SceneDriver, refusal
from cassl_sim.world import SimWorld

ARM_CODES = {DONE: answers.ARM_OK, CANCELED: answers.ARM_OK, COLLISION: answers.ARM_COLLISION,
             TRACKING: answers.ARM_OFF_GOAL}  # any other kind of end: ARM_ERROR


def _typed(defaults, values: dict):
    """A config dataclass with the parameters it names, typed as its defaults are (as the nodes read them)."""
    return type(defaults)(**{k: type(v)(values.get(k, v)) for k, v in vars(defaults).items()})


class SimRobot:
    """One simulated robot with its own world, perception, planner and policy (cassl.orchestrator.trial.Robot)."""

    def __init__(self, parameters: Mapping[str, dict]) -> None:
        """`parameters`: the graph's node parameters by node (sim_world, perception, planner, policy_server, and
        the orchestrator's timeout_detection)."""
        sim, perception, planner, policy = (dict(parameters.get(n, {})) for n in
                                            ("sim_world", "perception", "planner", "policy_server"))
        detection_timeout = float(parameters.get("orchestrator", {}).get("timeout_detection", 5.0))
        self.world = SimWorld(int(sim.get("seed", 0)), use_egl=bool(sim.get("use_egl", True)))
        physics = SteppedPhysics(self.world, int(sim.get("seed", 0)), bool(sim.get("kinematic_free_space", False)))
        self.lock = physics.lock
        self.arm, self.hand, self.scene = ArmDriver(physics), HandDriver(physics), SceneDriver(physics)
        self.head = CameraDriver(physics, bool(sim.get("depth_noise", True)))
        self.detection_frames = max(1, math.ceil(detection_timeout * float(sim.get("camera_rate", 15.0))))
        self.detection_timeout = detection_timeout
        fg, det = _typed(ForegroundConfig(), perception), _typed(DetectionConfig(), perception)
        error = fg.check() or det.check()
        if error:
            raise ValueError(f"perception: {error}")
        intr = self.head.intrinsics
        self.camera_position, self.camera_rotation = rd.camera_pose()
        self.perception = Perception(Camera(intr.fx, intr.fy, intr.cx, intr.cy, self.camera_position,
                                            self.camera_rotation), int(perception.get("background_frames", 5)), fg, det)
        config = _typed(PlannerConfig(), planner)
        plan_intr = Intrinsics(intr.width, intr.height, *(float(planner.get(k, getattr(Intrinsics(), k)))
                                                          for k in ("fx", "fy", "cx", "cy")))
        self.planner = PlanService(PlannerCore(config), plan_intr, rd.camera_pose(),
                                   float(planner.get("obstacle_padding", 0.01)))
        self.policy = PolicyCore(n_patches=int(policy.get("n_patches", 150)),
                                 patch_scale=float(policy.get("patch_scale", 1.0)),
                                 epsilon_post=float(policy.get("epsilon_post", 0.15)),
                                 epsilon_pre=float(policy.get("epsilon_pre", 0.7)))
        self.ik = ArmIK()
        self.background_stale = True  # learned on the first trial, and again after a detection other than one object

    # ---- the trial's verbs ------------------------------------------------------------------------------
    def reset(self) -> float:
        reset_at, _ = self._scene(RESET)
        if self.background_stale:  # the reset's first frames: those the graph's perception learns
            self.perception.relearn()
            while not self.perception.learn(*self.frame()[:2]):
                pass
            self.background_stale = False
        return reset_at

    def place(self, object_id: str, seed: int, pose: Pose | None) -> tuple[Pose | None, float]:
        stamp, poses = self._scene(PLACE, [object_id], seed, [pose] if pose is not None else [])
        return (poses[0] if poses else None), stamp

    def perceive(self, after: float) -> Seen:
        for _ in range(self.detection_frames):
            rgb, depth, rgb_msg = self.frame()
            found = detected_objects(self.perception.process(rgb, depth), rgb_msg.header.stamp)
            if found.objects:
                self.background_stale = len(found.objects) != 1
                return Seen(found, rgb_msg, depth)
        self.background_stale = True
        raise TrialFailed(GraspTrial.OUTCOME_NO_DETECTION, f"no object detected within {self.detection_timeout:g} s")

    def choose(self, trial: PlannedTrial, sampling: Sampling, seen: Seen) -> Decision:
        try:
            answer = self.policy.answer(answers.grasp_request(trial, sampling, seen))
        except PolicyRequestError as e:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"policy: {e}") from None
        return answers.decision_of(response_of(answer))

    def camera(self) -> tuple[Intrinsics, np.ndarray, np.ndarray]:
        return self.head.intrinsics, self.camera_position, self.camera_rotation

    def plan(self, after: float, position: np.ndarray, quaternion: np.ndarray, seen: Seen, seed: int) -> Trajectory:
        goal = PoseStamped()
        goal.header.frame_id = records.BASE_FRAME
        goal.pose = records.pose(position, quaternion)
        request = PlanArm.Request(start=self.arm.joint_state(), goal_pose=goal, obstacles=seen.detections,
                                  allowed_contacts=[str(seen.target.id)], seed=seed)
        return answers.planned(self.planner.answer(request)[0])

    def set_mode(self, mode: int) -> None:
        self.hand.set_mode(mode)

    def move(self, trajectory: Trajectory, what: str, guarded: bool = False, may_stop: bool = False,
             open_hand: bool = False) -> Moved:
        if open_hand:
            self.hand.open()
        outcome = self.arm.follow(trajectory_msg(trajectory), stop_on_contact=guarded)
        answers.check_motion(ARM_CODES.get(outcome.kind, answers.ARM_ERROR), outcome.message, what, may_stop)
        if guarded:
            return Moved(answers.arm_positions(outcome.final_state), outcome.touched)
        return Moved(trajectory.positions[-1])

    def close(self, effort: float) -> bool:
        self.hand.close(force_of(float(effort)))
        with self.lock:
            return answers.fingers_closing_on_something(self.hand.status()) > 0

    def arm_after_close(self) -> np.ndarray:
        with self.lock:
            return np.array(self.world.arm_positions())

    def held(self, placed: Pose, seen: Seen) -> tuple[bool, str]:
        return answers.risen(placed, self._scene(PLACE)[1])

    # ---- beside the trial -------------------------------------------------------------------------------
    def load_policy(self, checkpoint: Path) -> None:
        self.policy.load(checkpoint)

    def clock(self) -> float:
        """The robot's clock: its world's sim time [s]."""
        return self.world.time

    def shutdown(self) -> None:
        """Disconnect the world (the planner's OMPL objects live as long as the process: leave it with os._exit)."""
        self.world.close()

    def _scene(self, command: int, object_ids=(), seed: int = 0, poses=()) -> tuple[float, list[Pose]]:
        """A scene command as the placement step answers it: an answer for other objects than asked is an error."""
        try:
            stamp, ids, placed = self.scene.command(command, list(object_ids), seed, list(poses))
        except (KeyError, ValueError) as exc:
            raise TrialFailed(GraspTrial.OUTCOME_ERROR, f"placement: {refusal(exc)}") from None
        if command != PLACE or object_ids:  # not the judge's query of what lies there
            answers.check_placed(list(object_ids), ids)
        return stamp, placed

    def frame(self) -> tuple[np.ndarray, np.ndarray, object]:
        """The head camera's next frame as perception reads it off the wire: RGB, depth [m] and the RGB image."""
        with self.lock:
            frame = self.head.render()
            stamp = time_msg(self.world.time)
        rgb_msg = to_image_msg(frame.rgb, "rgb8", rd.CAMERA_FRAME, stamp)
        depth = depth_metres(to_image_msg(frame.depth, "32FC1", rd.CAMERA_FRAME, stamp))
        return from_image_msg(rgb_msg, "rgb8"), depth, rgb_msg
