"""The simulated world: table, robot, objects, head camera, one PyBullet DIRECT client (ROS-free).

base_link is the world frame (the robot's base sits at the origin, fixed). Physics runs at `TIMESTEP`
(240 Hz). The arm moves either kinematically (`set_arm`: teleport, for resets and the fast trial's
free-space segment) or along a `JointPath` tracked by position-controlled motors with Fetch's joint
efforts (`start_path`, stepped by `step`); every contact-rich motion uses the motors.
"""

from __future__ import annotations

import math
import pkgutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from cassl_base import description as rd
from cassl_base.camera import Intrinsics
from cassl_base.workcell import TABLE_CENTER, TABLE_HEIGHT, TABLE_SIZE, WORKSPACE
from cassl_sim import camera, objects
from cassl_sim.gripper import Gripper

TIMESTEP = 1.0 / 240.0
SOLVER_ITERATIONS = 50  # bullet default; 20-30 weaken friction enough that held grasps slip
TABLE_FRICTION = 0.5
FINGER_FRICTION = 1.0
CONTACT_DISTANCE = 0.001  # m: manifold points farther apart than this are not touching
FINGER_SPINNING_FRICTION = 1.0
EGL_WARM_UP = 2  # frames: a new EGL context's first two differ from its later ones of the same scene (RGB only)
REBUILD_AFTER = 100  # removed objects: PyBullet keeps a removed mesh body's shapes (about 60 kB each) until a reset


class JointPath:
    """A piecewise-linear arm joint path: times [s] from its start (increasing), positions (n x 7)."""

    def __init__(self, times, positions) -> None:
        self.times = np.asarray(times, dtype=float)
        self.positions = np.asarray(positions, dtype=float)
        if self.positions.ndim != 2 or self.positions.shape[1] != 7 or len(self.times) != len(self.positions):
            raise ValueError("a joint path needs n times and n x 7 positions")
        if len(self.times) < 1 or np.any(np.diff(self.times) <= 0) or self.times[0] < 0:
            raise ValueError("path times must start at >= 0 and increase strictly")

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity at time t (clamped to the ends)."""
        if t <= self.times[0]:
            return self.positions[0], np.zeros(7)
        if t >= self.times[-1]:
            return self.positions[-1], np.zeros(7)
        k = int(np.searchsorted(self.times, t)) - 1
        dt = self.times[k + 1] - self.times[k]
        rate = (self.positions[k + 1] - self.positions[k]) / dt
        return self.positions[k] + rate * (t - self.times[k]), rate

    @staticmethod
    def through(waypoints, speed_scale: float = 1.0, min_segment: float = TIMESTEP) -> JointPath:
        """Time a joint path through waypoints so no joint exceeds speed_scale x its velocity limit."""
        wp = np.asarray(waypoints, dtype=float)
        limits = np.asarray(rd.ARM_VELOCITY) * speed_scale
        times = [0.0]
        for a, b in zip(wp[:-1], wp[1:]):
            times.append(times[-1] + max(min_segment, float(np.max(np.abs(b - a) / limits))))
        return JointPath(times, wp)


@dataclass
class PlacedObject:
    object_id: str
    body: int
    spec: objects.ObjectSpec


class SimWorld:
    """One physics world. `seed` drives every random draw (placement, depth noise)."""

    def __init__(self, seed: int = 0, use_egl: bool = True, include_head: bool = True) -> None:
        self.pb = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        self.renderer = self.pb.ER_TINY_RENDERER
        self.egl = False
        if use_egl:
            egl = pkgutil.get_loader("eglRenderer")
            if egl is not None and self.pb.loadPlugin(egl.get_filename(), "_eglRendererPlugin") >= 0:
                self.egl, self.renderer = True, self.pb.ER_BULLET_HARDWARE_OPENGL
        self.rng = np.random.default_rng(seed)
        self.include_head = include_head
        self.removed = 0  # objects removed since the world was built
        self.time = 0.0
        self.steps = 0  # physics steps so far: durations of motions are counted in steps (times would round)
        self.objects: dict[str, PlacedObject] = {}
        self.path: JointPath | None = None
        self.path_steps = 0  # physics steps since the path started (a count: absolute times would round)
        self.intrinsics = Intrinsics()
        self._clean: tuple[tuple, camera.Frame] | None = None  # the last clean render and its scene key
        self._build()
        if self.egl and self.camera_link is not None:
            for _ in range(EGL_WARM_UP):
                self._render_clean(False)

    # ---- construction -------------------------------------------------------------------------------------
    def _build(self) -> None:
        pb = self.pb
        pb.setGravity(0, 0, -9.81)
        pb.setTimeStep(TIMESTEP)
        pb.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS)
        half = [s / 2 for s in TABLE_SIZE]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.42, 0.3, 1])
        self.table = pb.createMultiBody(0, col, vis, [TABLE_CENTER[0], TABLE_CENTER[1], TABLE_HEIGHT - half[2]])
        pb.changeDynamics(self.table, -1, lateralFriction=TABLE_FRICTION)
        # The floor is only seen: a collision plane costs ~15% of every step and nothing lands on it that matters.
        floor_vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[3, 3, 0.001], rgbaColor=[0.75, 0.75, 0.75, 1])
        self.floor = pb.createMultiBody(0, -1, floor_vis, [0, 0, 0])
        with tempfile.TemporaryDirectory() as tmp:
            path = rd.write_urdf(Path(tmp) / "fetch_cassl.urdf", self.include_head)
            self.robot = pb.loadURDF(str(path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"base_link": -1}
        for i in range(pb.getNumJoints(self.robot)):
            info = pb.getJointInfo(self.robot, i)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
            pb.setJointMotorControl2(self.robot, i, pb.VELOCITY_CONTROL, force=0)
        self.arm = [self.joint_index[j] for j in rd.ARM_JOINTS]
        self.tcp = self.link_index[rd.TCP_FRAME]
        self.palm = self.link_index["gripper_link"]
        self.hand_links = {self.palm} | {i for n, i in self.link_index.items() if n.startswith("finger_")}
        self.gripper = Gripper(pb, self.robot, self.joint_index)
        for link in self.gripper.links:
            pb.changeDynamics(self.robot, link, lateralFriction=FINGER_FRICTION,
                              spinningFriction=FINGER_SPINNING_FRICTION)
        self.camera_link = self.link_index.get(rd.CAMERA_FRAME)
        self.reset_robot()

    def reset(self) -> None:
        """An empty table and the robot at home. Every REBUILD_AFTER removed objects the world is built anew, as
        a restarted sim would build it, which frees what PyBullet keeps of removed bodies (a trial in a rebuilt
        world is the trial in a long-lived one, to the bit: tests/sim/test_core.py)."""
        self.clear_objects()
        self.stop_path()
        if self.removed >= REBUILD_AFTER:
            self.pb.resetSimulation()
            self.removed = 0
            self._build()
        self.reset_robot()

    # ---- robot --------------------------------------------------------------------------------------------
    def reset_robot(self, q: tuple[float, ...] = rd.HOME) -> None:
        """Teleport the arm to `q` (home by default) with the gripper open in basic mode."""
        self.set_arm(q)
        self.hold_arm(q)
        self.gripper.reset()

    def set_arm(self, q) -> None:
        """Set the arm joints kinematically (at rest)."""
        for k, j in enumerate(self.arm):
            self.pb.resetJointState(self.robot, j, q[k], 0.0)

    def hold_arm(self, q) -> None:
        """Position-control the arm joints towards `q` with Fetch's joint efforts."""
        self.pb.setJointMotorControlArray(self.robot, self.arm, self.pb.POSITION_CONTROL, targetPositions=list(q),
                                          forces=list(rd.ARM_EFFORT), positionGains=[0.3] * 7,
                                          velocityGains=[1.0] * 7)

    def arm_positions(self) -> list[float]:
        return [s[0] for s in self.pb.getJointStates(self.robot, self.arm)]

    def joint_states(self) -> tuple[list[str], list[float], list[float], list[float]]:
        """Names, positions, velocities and applied efforts of every movable joint (arm, then gripper)."""
        names = list(rd.ARM_JOINTS) + list(rd.GRIPPER_JOINTS)
        states = self.pb.getJointStates(self.robot, [self.joint_index[n] for n in names])
        return names, [s[0] for s in states], [s[1] for s in states], [s[3] for s in states]

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3x3 rotation of a robot link frame."""
        state = self.pb.getLinkState(self.robot, link, computeForwardKinematics=True)
        return np.array(state[4]), np.array(self.pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.link_pose(self.tcp)

    def ik(self, position, quaternion, tolerance: float = 0.005, seed_q=None) -> list[float] | None:
        """Arm joints placing the TCP at a pose (base_link), within `tolerance` m and ~3 deg; None if none.

        The TCP lies on the wrist-roll axis, so a residual error about the approach axis is taken out by
        turning the wrist roll before IK is run again.
        """
        saved = self.arm_positions()
        target = np.array(self.pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        seeds = [list(seed_q)] if seed_q is not None else []
        seeds += [list(rd.HOME), [float(v) for v in self.rng.uniform(rd.ARM_LOWER, rd.ARM_UPPER)]]
        best = None
        for seed in seeds:
            q = seed
            for _ in range(4):
                q = self._ik_once(position, quaternion, q)
                pos, rot = self.tcp_pose()
                err = rot.T @ target
                angle = math.acos(max(-1.0, min(1.0, (np.trace(err) - 1) / 2)))
                if np.linalg.norm(pos - np.asarray(position)) < tolerance and angle < 0.05:
                    best = q
                    break
                q = list(q)
                q[6] = (q[6] + math.atan2(err[2, 1], err[1, 1]) + math.pi) % (2 * math.pi) - math.pi
            if best is not None:
                break
        self.set_arm(saved)
        return best

    def _ik_once(self, position, quaternion, seed) -> list[float]:
        self.set_arm(seed)
        q = self.pb.calculateInverseKinematics(
            self.robot, self.tcp, list(position), list(quaternion), lowerLimits=list(rd.ARM_LOWER),
            upperLimits=list(rd.ARM_UPPER), jointRanges=[hi - lo for lo, hi in zip(rd.ARM_LOWER, rd.ARM_UPPER)],
            restPoses=list(seed), maxNumIterations=100, residualThreshold=1e-5)
        q = rd.wrap_to_limits(q[:7], clamp=True)
        self.set_arm(q)
        return q

    def start_path(self, path: JointPath) -> None:
        """Follow `path` from now on with the arm's position-controlled motors."""
        self.path, self.path_steps = path, 0

    def path_done(self) -> bool:
        return self.path is None or self.path_steps * TIMESTEP >= self.path.duration - 1e-9

    def stop_path(self) -> None:
        """Stop where the arm is now and hold it there."""
        self.path = None
        self.hold_arm(self.arm_positions())

    def move_kinematic(self, path: JointPath, resolution: float = 0.02) -> str:
        """Set the arm along `path` (free space: no physics is stepped) every `resolution` rad (L2 in joint
        space), checking every robot link against the table and the objects at each point; the sim time
        advances by the path's duration. Stops at the last free configuration when a link touches something
        and returns what it touched ('table' or an object id); '' when the arm got to the path's end."""
        q_free = np.asarray(self.arm_positions())
        others = {"table": self.table, **{key: placed.body for key, placed in self.objects.items()}}
        t, q = path.times, path.positions
        for k in range(len(t) - 1):
            n = max(1, int(math.ceil(float(np.linalg.norm(q[k + 1] - q[k])) / resolution)))
            for s in np.arange(1, n + 1) / n:
                q_next = q[k] + s * (q[k + 1] - q[k])
                self.set_arm(q_next)
                touched = next((name for name, body in others.items()
                                if self.pb.getClosestPoints(self.robot, body, 0.0)), "")
                if touched:
                    self.set_arm(q_free)
                    self.hold_arm(q_free)
                    self.time += t[k] + s * (t[k + 1] - t[k])
                    return touched
                q_free = q_next
        self.hold_arm(q_free)
        self.time += path.duration
        return ""

    def hand_touches(self) -> list[str]:
        """What the hand (palm and fingers) touches now: 'table' and/or object ids."""
        bodies = {c[2] for c in self.pb.getContactPoints(bodyA=self.robot)
                  if c[3] in self.hand_links and c[8] < CONTACT_DISTANCE}
        names = {self.table: "table", **{placed.body: key for key, placed in self.objects.items()}}
        return sorted(names[b] for b in bodies if b in names)

    def step(self, n: int = 1) -> None:
        """Advance physics n steps, running the arm path and the gripper's under-actuation logic."""
        for _ in range(n):
            if self.path is not None:
                self.path_steps += 1
                self.hold_arm(self.path.sample(self.path_steps * TIMESTEP)[0])
            self.gripper.update()
            self.pb.stepSimulation()
            self.time += TIMESTEP
            self.steps += 1

    # ---- contacts -----------------------------------------------------------------------------------------
    def robot_contacts(self, other: int) -> list[tuple[int, float]]:
        """(robot link, normal force) of every touching contact between the robot and body `other`."""
        return [(c[3], c[9]) for c in self.pb.getContactPoints(bodyA=self.robot, bodyB=other)
                if c[8] < CONTACT_DISTANCE]

    def hand_force(self) -> np.ndarray:
        """The force [N] on the hand from what it touches, base_link: the contacts' normal forces summed (what a
        wrist force sensor reads, less gravity)."""
        force = np.zeros(3)
        for c in self.pb.getContactPoints(bodyA=self.robot):
            if c[3] in self.hand_links and c[2] != self.robot and c[8] < CONTACT_DISTANCE:
                force += c[9] * np.asarray(c[7])  # along the normal on the other body, towards the hand
        return force

    def touching_contacts(self) -> list[tuple[int, int, float]]:
        """(robot link, other body, normal force [N]) of every touching contact of the robot with something else."""
        return [(c[3], c[2], c[9]) for c in self.pb.getContactPoints(bodyA=self.robot)
                if c[2] != self.robot and c[8] < CONTACT_DISTANCE]

    def in_collision(self, q, margin: float = 0.0) -> bool:
        """Whether arm configuration `q` puts any robot link within `margin` of the table (kinematic check)."""
        saved = self.arm_positions()
        self.set_arm(q)
        hit = bool(self.pb.getClosestPoints(self.robot, self.table, margin))
        self.set_arm(saved)
        return hit

    # ---- objects ------------------------------------------------------------------------------------------
    def clear_objects(self) -> None:
        for placed in self.objects.values():
            self.pb.removeBody(placed.body)
        self.removed += len(self.objects)
        self.objects.clear()

    def place(self, spec: objects.ObjectSpec, x: float | None = None, y: float | None = None,
              yaw: float | None = None, random_tilt: bool = True, settle: bool = True,
              orientation: tuple[float, float, float, float] | None = None) -> PlacedObject:
        """Put an object on the table (resting on it at x, y); unspecified x, y, yaw come from the world's RNG.

        With `random_tilt` the object starts in a random orientation and falls to a stable rest; without it
        it keeps its reference orientation (the canonical-orientation protocol) turned by `yaw`. An explicit
        `orientation` quaternion overrides both.
        """
        x = float(self.rng.uniform(*WORKSPACE[0])) if x is None else x
        y = float(self.rng.uniform(*WORKSPACE[1])) if y is None else y
        yaw = float(self.rng.uniform(-math.pi, math.pi)) if yaw is None else yaw
        if orientation is not None:
            orientation = tuple(float(v) for v in orientation)
        elif random_tilt:
            q = self.rng.standard_normal(4)
            tilt = tuple(float(v) for v in q / np.linalg.norm(q))
            orientation = self.pb.multiplyTransforms([0, 0, 0], self.pb.getQuaternionFromEuler([0, 0, yaw]),
                                                     [0, 0, 0], tilt)[1]
        else:
            orientation = self.pb.getQuaternionFromEuler([0, 0, yaw])
        body = objects.spawn(self.pb, spec, [x, y, TABLE_HEIGHT + 0.3], orientation)
        placed = PlacedObject(spec.object_id, body, spec)
        lo, hi = self.object_bounds(placed)
        centre = (lo + hi) / 2
        pos, orn = self.pb.getBasePositionAndOrientation(body)
        self.pb.resetBasePositionAndOrientation(
            body, [pos[0] + x - centre[0], pos[1] + y - centre[1], pos[2] - lo[2] + TABLE_HEIGHT + 0.002], orn)
        key, n = spec.object_id, 1
        while key in self.objects:
            key, n = f"{spec.object_id}#{n}", n + 1
        self.objects[key] = placed
        if settle:
            self.settle()
        return placed

    def settle(self, max_time: float = 1.5) -> None:
        """Step until every object is at rest (or max_time)."""
        for _ in range(int(max_time / TIMESTEP / 10)):
            self.step(10)
            if all(np.linalg.norm(self.pb.getBaseVelocity(o.body)[0]) < 0.005
                   and np.linalg.norm(self.pb.getBaseVelocity(o.body)[1]) < 0.05 for o in self.objects.values()):
                return

    def object_pose(self, placed: PlacedObject) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return self.pb.getBasePositionAndOrientation(placed.body)

    def object_bounds(self, placed: PlacedObject) -> tuple[np.ndarray, np.ndarray]:
        """Tight axis-aligned bounds (lo, hi) of the object in base_link, from its hull points [m].

        (pybullet's getAABB is loose: it boxes the rotated local box plus a margin.)
        """
        pos, orn = self.object_pose(placed)
        rot = np.array(self.pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        pts = objects.vertices(placed.spec) @ rot.T + np.asarray(pos)
        return pts.min(0), pts.max(0)

    def object_top(self, placed: PlacedObject) -> float:
        """z of the object's highest point [m]."""
        return float(self.object_bounds(placed)[1][2])

    # ---- camera -------------------------------------------------------------------------------------------
    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Pose of head_camera_rgb_optical_frame in base_link."""
        if self.camera_link is None:
            raise RuntimeError("world built without the head")
        return self.link_pose(self.camera_link)

    def render(self, noise: bool = True, with_segmentation: bool = False,
               rng: np.random.Generator | None = None) -> camera.Frame:
        """An RGB-D frame from the head camera, its depth noise drawn from `rng` (default: the world's RNG);
        segmentation only when asked (tests, never the learner)."""
        key = self._scene_key()
        if with_segmentation or self._clean is None or self._clean[0] != key:
            clean = self._render_clean(with_segmentation)
            clean.rgb.flags.writeable = clean.depth.flags.writeable = False  # shared by the frames that follow
            self._clean = (key, clean)
        return camera.with_noise(self._clean[1], (rng or self.rng) if noise else None)

    def _render_clean(self, with_segmentation: bool) -> camera.Frame:
        pos, rot = self.camera_pose()
        return camera.render_clean(self.pb, pos, rot, self.intrinsics, self.renderer, with_segmentation)

    def _scene_key(self) -> tuple:
        """Everything a frame shows: the objects placed and every body's pose and joint positions. Frames of one
        key are one render (its clean image), each with its own depth noise."""
        pb = self.pb
        bodies = [pb.getBodyUniqueId(i) for i in range(pb.getNumBodies())]
        return (tuple(self.objects), tuple(pb.getBasePositionAndOrientation(b) for b in bodies),
                tuple(s[0] for s in pb.getJointStates(self.robot, range(pb.getNumJoints(self.robot)))))

    def close(self) -> None:
        self.pb.disconnect()
