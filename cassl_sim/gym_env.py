"""The simulated grasping task as a Gymnasium environment over the in-process robot (cassl_sim.robot): an episode
is one grasp, so anyone's learning code can drive the simulated robot without the graph.

    import gymnasium as gym
    env = gym.make("cassl_sim.gym_env:cassl/Grasp-v0", split="train")   # or gym.vector.SyncVectorEnv(...)
    obs, info = env.reset(seed=0)      # an object of the split placed, seen and detected
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

`reset(seed)` draws an object of the split and a placement seed (or takes them from `options`), clears the table,
places the object and returns the head camera's RGB-D frame (depth in metres, 0 where the sensor reads nothing)
and the detection's box [x, y, w, h]; `step(action)` grasps at the action's patch centre (full-image pixels) with
its six controls (Table I: theta, alpha, beta, height, mode, force) through the project's one trial
(cassl.orchestrator.trial.run_grasp_trial) and returns the judged success as the reward, terminated=True, and
the outcome's name in `info` (success, missed, slipped, collision, unreachable, ...). The robot's settings are
the graph file's node parameters (config/graphs/cassl.yaml). A process that made an environment leaves with
os._exit, as the graph's nodes do: the planner's OMPL 1.7 aborts while its objects are destroyed at the
interpreter's exit.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from geometry_msgs.msg import Pose
from gymnasium import spaces

from cassl.engines.launch import robot_parameters
from cassl.experiment.objects import object_splits
from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.launch.experiment import graph_path
from cassl.orchestrator.failures import TrialFailed
from cassl.orchestrator.trial import Decision, Seen, run_grasp_trial
from cassl_base.codes import Phase
from cassl_base.image_conversion import from_image_msg
from cassl_learner import samplers
from cassl_learner.controls import CONTROLS
from cassl_msgs.msg import GraspTrial
from cassl_sim.camera import MAX_RANGE
from cassl_sim.robot import SimRobot

ENV_ID = "cassl/Grasp-v0"
PLACEMENT_TRIES = 10  # placements drawn in a reset until one is detected
LOW, HIGH = np.array([c.low for c in CONTROLS]), np.array([c.high for c in CONTROLS])
MODE = next(i for i, c in enumerate(CONTROLS) if c.discrete)
OUTCOMES = {v: k[len("OUTCOME_"):].lower() for k, v in vars(GraspTrial).items() if k.startswith("OUTCOME_")}


class NotDetected(RuntimeError):
    """A reset whose placement perception did not detect (every one of PLACEMENT_TRIES, or the one asked for)."""


def _upright(x: float, y: float, yaw: float) -> Pose:
    """The pose of an object standing upright at x, y turned by yaw."""
    pose = Pose()
    pose.position.x, pose.position.y = float(x), float(y)
    pose.orientation.z, pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return pose


class _Episode:
    """The robot as a step sees it: the episode's reset, placement and detection done, the action its decision."""

    def __init__(self, robot: SimRobot, reset_at: float, placed, seen: Seen, decision: Decision) -> None:
        self.robot, self.reset_at, self.placed, self.seen, self.decision = robot, reset_at, placed, seen, decision

    def __getattr__(self, name: str):
        return getattr(self.robot, name)

    def reset(self) -> float:
        return self.reset_at

    def place(self, object_id: str, seed: int, pose):
        return self.placed

    def perceive(self, after: float) -> Seen:
        return self.seen

    def choose(self, trial, sampling, seen) -> Decision:
        return self.decision


class GraspEnv(gym.Env):
    """One grasp an episode, on an object of `split` (config/objects.yaml: train, set_a, set_b, set_c or A, B, C)."""

    metadata = {"render_modes": []}

    def __init__(self, split: str = "train", graph: str = "cassl", use_egl: bool | None = None) -> None:
        objects = object_splits()
        if split not in objects:
            raise ValueError(f"unknown split {split!r} (known: {', '.join(objects)})")
        self.objects = tuple(objects[split])
        self.catalogue = {o for ids in objects.values() for o in ids}
        _, parameters = robot_parameters(graph_path(graph))
        if use_egl is not None:
            parameters["sim_world"] = {**parameters.get("sim_world", {}), "use_egl": use_egl}
        self.robot = SimRobot(parameters)
        intr = self.robot.head.intrinsics
        w, h = intr.width, intr.height
        self.observation_space = spaces.Dict({
            "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
            "depth": spaces.Box(0.0, MAX_RANGE, (h, w), np.float32),
            "box": spaces.Box(0, max(w, h), (4,), np.int64),
        })
        self.action_space = spaces.Dict({
            "patch": spaces.Box(np.zeros(2, np.float32), np.array([w - 1, h - 1], np.float32), dtype=np.float32),
            "controls": spaces.Box(LOW.astype(np.float32), HIGH.astype(np.float32), dtype=np.float32),
        })
        self.episode = 0
        self._scene: tuple | None = None  # reset's: (trial, reset time, placed, seen, observation)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """`options`, each optional: `object_id` (any catalogue object, instead of one drawn from the split),
        `placement` (the placement's seed, instead of a drawn one: the same seed, the same resting pose) and `pose`
        (x, y [m, base_link] and yaw [rad]: the object upright there, instead of dropped at a seeded pose)."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"object_id", "placement", "pose"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)} (known: object_id, placement, pose)")
        pose = _upright(*options["pose"]) if "pose" in options else None
        if "object_id" in options and options["object_id"] not in self.catalogue:
            raise ValueError(f"unknown object {options['object_id']!r}")
        placed_as_asked = bool({"placement", "pose"} & set(options))
        for _ in range(1 if placed_as_asked else PLACEMENT_TRIES):
            object_id = str(options.get("object_id", self.objects[int(self.np_random.integers(len(self.objects)))]))
            placement = int(options.get("placement", self.np_random.integers(2 ** 32)))
            trial = PlannedTrial(self.episode, int(Phase.EVALUATION), 0, -1, object_id, placement)
            reset_at = self.robot.reset()
            placed = self.robot.place(object_id, trial.seed, pose)
            try:
                seen = self.robot.perceive(placed[1])
            except TrialFailed:
                continue
            self._scene = (trial, reset_at, placed, seen, self._observation(seen))
            return self._scene[4], {"object_id": object_id, "seed": trial.seed}
        raise NotDetected("the placement was not detected" if placed_as_asked else
                           f"no placement of {PLACEMENT_TRIES} was detected")

    def step(self, action: dict):
        if self._scene is None:
            raise RuntimeError("reset() before step(): an episode is one grasp")
        trial, reset_at, placed, seen, observation = self._scene
        self._scene = None
        intr = self.robot.head.intrinsics
        x, y = np.clip(np.rint(np.asarray(action["patch"], float)), 0, [intr.width - 1, intr.height - 1]).astype(int)
        values = np.clip(np.asarray(action["controls"], float), LOW, HIGH)
        values[MODE] = np.rint(values[MODE])  # the hand's three modes
        decision = Decision(samplers.fixed(values), (int(x), int(y)))
        result = run_grasp_trial(_Episode(self.robot, reset_at, placed, seen, decision), trial, Sampling("greedy"))
        self.episode += 1
        info = {"outcome": OUTCOMES[result.outcome], "object_id": trial.object_id, "seed": trial.seed}
        return {k: v.copy() for k, v in observation.items()}, float(result.success), True, False, info

    @staticmethod
    def _observation(seen: Seen) -> dict[str, np.ndarray]:
        box = seen.target.bbox
        return {"rgb": from_image_msg(seen.rgb, "rgb8").copy(),
                "depth": np.nan_to_num(seen.depth, nan=0.0).astype(np.float32),
                "box": np.array([box.x_offset, box.y_offset, box.width, box.height], np.int64)}

    def close(self) -> None:
        if self.robot is not None:
            self.robot.shutdown()
            self.robot = None


gym.register(ENV_ID, entry_point=GraspEnv)
