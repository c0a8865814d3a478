"""`sim_world`: the PyBullet world as Fetch-like ROS 2 drivers (camera, joint states, arm, gripper, scene, clock).

One simulation thread builds the world (and its EGL context), renders, and advances the physics one 240 Hz
step at a time, `real_time_factor` times as fast as the wall clock (0: as fast as it can); with
`fast_forward_motions`, as fast as it can while an arm or gripper goal runs: then the camera pauses (a
frame costs more than the motion) and joint states and clock keep their rates per wall second instead of
per sim second. Placing objects restarts the camera's schedule: the first frame of the new scene follows at
once. The depth noise of the k-th frame after a scene command (place, clear, reset) is drawn from (the
command's seed, k), so the same scene gives the same frames whatever came before. Every stamp is sim time, published
on `clock` (/clock in the root namespace). Action and service callbacks only set commands and wait for
conditions the simulation thread checks after every step; every PyBullet call runs under one lock.
With `pause_between_goals`, physics is stepped only while an arm or gripper goal runs (placements settle
inside their own call): between goals the scene is at rest, the clock follows the wall clock and nothing is
stepped, so a trial's physics depends only on its commands, never on how long other nodes took. With
`kinematic_free_space`, free-space motions skip the dynamics: an arm trajectory without stop_on_contact while
the gripper is open and the hand touches nothing is followed by setting the joints along it (every robot link
checked against the table and objects at each point), and a gripper OPEN while the hand touches nothing sets
the fingers open in the mode's spread (what the sim's own fast trial does).
With `sim_services` false it serves only what a real robot offers (arm, hand, camera, joint states, the
hand's force on `wrist_wrench` as a wrist force sensor's) and `placement`, the placement step a person
answers on a real robot: no /sim/scene, no guarded_move (the guarded_move node then serves it as on a real arm).
Topics, actions and units: see docs/sim.md.
"""

from __future__ import annotations

import dataclasses
import math
import queue
import threading
import time
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Pose, WrenchStamped
from rclpy._rclpy_pybind11 import RCLError
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState

from cassl.errors import ConfigError
from cassl.image_conversion import camera_info_msg, to_image_msg
from cassl.robot import description as rd
from cassl.robot.hand import (
    CLOSED_POSITION,
    FORCE_RANGE,
    MODE_PINCH,
    MODE_WIDE,
    MODES_OF_ROBOTIQ,
    ROBOTIQ_MODES,
    SPREAD,
    force_of,
    validate_gripper_command,
)
from cassl.ros_time import time_msg, to_seconds
from cassl_msgs.action import ExecuteTrajectory
from cassl_msgs.srv import SceneCommand
from cassl_sim import objects
from cassl_sim.gripper import CLOSE_RATE, FINGER_SHARE, PROXIMAL_LEVER, STALL_RATE
from cassl_sim.trial import APPROACH_STOP_FORCE, TIPS_CROSSED
from cassl_sim.world import TIMESTEP, JointPath, SimWorld
from control_msgs.action import FollowJointTrajectory, GripperCommand
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status
from robotiq_3f_interfaces.srv import ChangeGraspingMode

GRIPPER_TIMEOUT = 2.5  # s (sim) for a close or open to finish
SQUEEZE_TIME = 0.15  # s after the fingers stall
SETTLE_TIME = 0.5  # s the arm may take to reach a trajectory's last point
TRACKING_TOLERANCE = 0.05  # rad
VELOCITY_MARGIN = 1.05  # a trajectory may ask this much over a joint's velocity limit
FEEDBACK_PERIOD = 0.05  # s (wall) between action feedback messages
KINEMATIC_RESOLUTION = 0.02  # rad (L2 in joint space) between the checks of a kinematic free-space motion
CAMERA_QUEUE = 30  # frames a camera publisher keeps for a reliable reader that fell behind (2 s at 15 Hz)
IDLE_WAKE = 0.05  # s (wall): longest sleep of the paused simulation thread between its streams


DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING = (
    "done", "canceled", "invalid joints", "invalid", "collision", "tracking")


@dataclass
class ArmOutcome:
    """How an arm motion ended: its kind (DONE, CANCELED, INVALID_JOINTS, INVALID, COLLISION, TRACKING), a
    readable message, and whether the hand touched something on the way."""
    kind: str
    message: str
    contact: bool = False
    final_state: JointState | None = None


class Schedule:
    """When a periodic stream is next due: every 1/rate s of sim time, or of wall time while fast-forwarding."""

    def __init__(self, rate: float) -> None:
        self.period = 1.0 / rate
        self.next_sim = self.next_wall = -math.inf

    def due(self, sim: float, wall: float, fast: bool) -> bool:
        return wall >= self.next_wall if fast else sim >= self.next_sim

    def sent(self, sim: float, wall: float) -> None:
        self.next_sim, self.next_wall = sim + self.period, wall + self.period

    def restart(self) -> None:
        self.next_sim = self.next_wall = -math.inf


def validate_trajectory(names, points) -> tuple[str, tuple[list[float], list[list[float]]] | None]:
    """Check a JointTrajectory's content; return (error message or '', (times, positions in ARM_JOINTS order))."""
    names = list(names)
    if sorted(names) != sorted(rd.ARM_JOINTS):
        return f"joint_names must be the 7 arm joints {list(rd.ARM_JOINTS)}, got {names}", None
    order = [names.index(j) for j in rd.ARM_JOINTS]
    if not points:
        return "trajectory has no points", None
    times, positions = [], []
    for k, point in enumerate(points):
        t = to_seconds(point.time_from_start)
        q = list(point.positions)
        if len(q) != 7:
            return f"point {k} has {len(q)} positions, expected 7", None
        q = [q[i] for i in order]
        if not all(math.isfinite(v) for v in q):
            return f"point {k} has a non-finite position", None
        for j, v in enumerate(q):
            if not rd.ARM_LOWER[j] - 1e-9 <= v <= rd.ARM_UPPER[j] + 1e-9:
                return (f"point {k}: {rd.ARM_JOINTS[j]} = {v:.4f} rad beyond its limits "
                        f"[{rd.ARM_LOWER[j]:.4f}, {rd.ARM_UPPER[j]:.4f}]"), None
        if times and t <= times[-1]:
            return f"point {k}: time_from_start {t:.4f} s does not increase (previous {times[-1]:.4f} s)", None
        times.append(t)
        positions.append(q)
    return "", (times, positions)


class SimWorldNode(Node):
    """The simulated Fetch: head camera, /joint_states, arm and gripper actions, /sim/scene (also served as
    `placement`, the trial's placement step) and /clock."""

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_world", **kwargs)
        p = self.declare_parameter
        self.seed = int(p("seed", 0).value)
        self.real_time_factor = float(p("real_time_factor", 1.0).value)
        self.camera_rate = float(p("camera_rate", 15.0).value)
        self.joint_state_rate = float(p("joint_state_rate", 50.0).value)
        self.clock_rate = float(p("clock_rate", 100.0).value)
        self.fast_forward_motions = bool(p("fast_forward_motions", False).value)
        self.pause_between_goals = bool(p("pause_between_goals", False).value)
        self.kinematic_free_space = bool(p("kinematic_free_space", False).value)
        self.depth_noise = bool(p("depth_noise", True).value)
        sim_services = bool(p("sim_services", True).value)
        use_egl = bool(p("use_egl", True).value)
        initial = [str(v) for v in p("initial_objects", [""]).value if v]
        if self.real_time_factor < 0 or not 0 < self.camera_rate <= 60 or self.joint_state_rate <= 0 \
                or self.clock_rate <= 0:
            raise ConfigError("real_time_factor >= 0, camera_rate in (0, 60], joint_state_rate and clock_rate > 0")
        self.lock = threading.Lock()
        self.sim_calls: queue.SimpleQueue = queue.SimpleQueue()  # work that must run on the simulation thread
        self.busy_arm = False
        self.busy_gripper = False
        self.watches: list = []  # (condition, Event) pairs checked after every step (_until)
        self.wake = threading.Event()  # a paused simulation thread has work: a sim call or a goal
        self.scene_changed = False  # objects were placed: the camera's schedule restarts (simulation thread)
        self.noise_seed, self.frame_index = self.seed, 0  # frame k after a scene command: noise from (seed, k)
        qos = QoSProfile(depth=CAMERA_QUEUE, reliability=ReliabilityPolicy.RELIABLE)
        self.rgb_pub = self.create_publisher(Image, "head_camera/rgb/image_raw", qos)
        self.depth_pub = self.create_publisher(Image, "head_camera/depth_registered/image_raw", qos)
        self.info_pub = self.create_publisher(CameraInfo, "head_camera/rgb/camera_info", qos)
        self.joint_pub = self.create_publisher(JointState, "joint_states", 10)
        self.wrench_pub = self.create_publisher(WrenchStamped, "wrist_wrench", 10)
        self.clock_pub = self.create_publisher(Clock, "clock", 10)
        group = ReentrantCallbackGroup()
        self.arm_server = ActionServer(self, FollowJointTrajectory, "arm_controller/follow_joint_trajectory",
                                       self._follow_joint_trajectory, goal_callback=self._arm_goal,
                                       cancel_callback=lambda _: CancelResponse.ACCEPT, callback_group=group)
        self.guarded_server = ActionServer(self, ExecuteTrajectory, "guarded_move", self._guarded_move,
                                           goal_callback=self._arm_goal,
                                           cancel_callback=lambda _: CancelResponse.ACCEPT,
                                           callback_group=group) if sim_services else None
        self.gripper_server = ActionServer(self, GripperCommand, "gripper/gripper_cmd", self._gripper_cmd,
                                           goal_callback=self._gripper_goal, callback_group=group)
        self.mode_srv = self.create_service(ChangeGraspingMode, "gripper/change_grasping_mode",
                                            self._change_grasping_mode, callback_group=group)
        self.status_pub = self.create_publisher(Status, "gripper/status", 10)
        if sim_services:
            self.scene_srv = self.create_service(SceneCommand, "sim/scene", self._scene, callback_group=group)
        # the orchestrator's placement step, which a person answers on a real robot (`cassl placement`)
        self.placement_srv = self.create_service(SceneCommand, "placement", self._scene, callback_group=group)
        for object_id in initial:
            objects.get(object_id)  # unknown ids fail here, before the world starts
        self.running = True
        ready = threading.Event()
        self.thread = threading.Thread(target=self._loop, args=(use_egl, initial, ready), name="sim_world",
                                       daemon=True)
        self.thread.start()
        ready.wait()
        self.get_logger().info(f"sim_world up (seed {self.seed}, EGL {self.world.egl}, "
                               f"real_time_factor {self.real_time_factor})")

    # ---- simulation loop ----------------------------------------------------------------------------------
    def _loop(self, use_egl: bool, initial: list[str], ready: threading.Event) -> None:
        # The world is built here: an EGL context belongs to the thread that made it, and this one renders.
        with self.lock:
            self.world = SimWorld(self.seed, use_egl=use_egl)
            for object_id in initial:
                self.world.place(objects.get(object_id))
        ready.set()
        camera = Schedule(self.camera_rate)
        streams = (camera, Schedule(self.joint_state_rate), Schedule(self.clock_rate))
        wall0, sim0 = time.monotonic(), self.world.time
        while self.running and self.context.ok():
            if self._run_sim_calls():  # a placement's settling stepped the physics: pace from here
                wall0, sim0 = time.monotonic(), self.world.time
            if self.scene_changed:
                camera.restart()
                self.scene_changed = False
            moving = self.busy_arm or self.busy_gripper
            if self.pause_between_goals and not self.watches:  # no goal is waiting on physics
                wall0, sim0 = self._idle(streams, wall0, sim0)
                continue
            fast = self.fast_forward_motions and moving
            now, wall = self.world.time, time.monotonic()
            due = [stream.due(now, wall, fast) for stream in streams]
            due[0] = due[0] and not fast  # no frames while fast-forwarding: rendering costs more than the motion
            try:
                due[0] = self._tick(*due)
            except RCLError:  # the context went down under us (shutdown): stop quietly
                break
            for stream, was_due in zip(streams, due):
                if was_due:
                    stream.sent(now, wall)
            wall = time.monotonic()
            if fast or self.real_time_factor == 0:
                wall0, sim0 = wall, now
                continue
            ahead = (now - sim0) / self.real_time_factor - (wall - wall0)
            if ahead > 0:
                time.sleep(ahead)
            elif ahead < -0.5:  # fell behind (slow machine): do not try to catch up
                wall0, sim0 = wall, now

    def _idle(self, streams, wall0: float, sim0: float) -> tuple[float, float]:
        """One paused turn: publish what is due without stepping, then sleep until the next stream is due or
        work arrives; the sim clock follows the wall clock (at real_time_factor, 1 when 0)."""
        rate = self.real_time_factor or 1.0
        wall = time.monotonic()
        with self.lock:
            self.world.time = max(self.world.time, sim0 + (wall - wall0) * rate)
            now = self.world.time
        due = [stream.due(now, wall, False) for stream in streams]
        if any(due):
            try:
                due[0] = self._tick(*due, step=False)
            except RCLError:
                self.running = False
                return wall0, sim0
            for stream, was_due in zip(streams, due):
                if was_due:
                    stream.sent(now, wall)
        wait = min(max(0.0, (stream.next_sim - now) / rate) for stream in streams)
        self.wake.wait(min(wait, IDLE_WAKE))
        self.wake.clear()
        return wall0, sim0

    def _run_sim_calls(self) -> bool:
        """Run the queued calls (scene changes): bodies created off this thread never reach the EGL renderer.
        Returns whether there were any."""
        ran = not self.sim_calls.empty()
        while not self.sim_calls.empty():
            call, done, outcome = self.sim_calls.get()
            try:
                with self.lock:
                    outcome.append(call())
            except Exception as exc:  # handed back to the waiting service callback
                outcome.append(exc)
            done.set()
        return ran

    def _on_sim_thread(self, call):
        """Run `call` on the simulation thread, under the lock; return its result or raise its exception."""
        done, outcome = threading.Event(), []
        self.sim_calls.put((call, done, outcome))
        self.wake.set()
        while not done.wait(0.1):
            if not self.running:
                raise RuntimeError("the simulation stopped")
        if isinstance(outcome[0], Exception):
            raise outcome[0]
        return outcome[0]

    def _tick(self, camera: bool, joints: bool, clock: bool, step: bool = True) -> bool:
        """Publish what is due (stamped with the sim time before the step), then one physics step. Returns
        whether a frame went out: none while fast-forwarding a goal, decided under the lock, as a goal that
        started since the loop looked is already moving (a frame then would shift later frames' noise)."""
        frame = None
        with self.lock:
            now = self.world.time
            camera = camera and not (self.fast_forward_motions and (self.busy_arm or self.busy_gripper))
            if clock:
                self.clock_pub.publish(Clock(clock=time_msg(now)))
            if joints:
                self._publish_joints(now)
                self.status_pub.publish(self._hand_status())
            if camera:
                rng = np.random.default_rng([self.noise_seed, self.frame_index])
                self.frame_index += 1
                frame = self.world.render(noise=self.depth_noise, rng=rng)
            if step:
                self.world.step()
                self._check_watches()
        if frame is not None:
            self._publish_frame(frame, now)
        return camera

    def _publish_joints(self, now: float) -> None:
        names, pos, vel, eff = self.world.joint_states()
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = time_msg(now)
        self.joint_pub.publish(msg)
        wrench = WrenchStamped()
        wrench.header.stamp, wrench.header.frame_id = msg.header.stamp, rd.BASE_FRAME
        force = wrench.wrench.force
        force.x, force.y, force.z = (float(f) for f in self.world.hand_force())
        self.wrench_pub.publish(wrench)

    def _publish_frame(self, frame, now: float) -> None:
        stamp = time_msg(now)
        self.rgb_pub.publish(to_image_msg(frame.rgb, "rgb8", rd.CAMERA_FRAME, stamp))
        self.depth_pub.publish(to_image_msg(frame.depth, "32FC1", rd.CAMERA_FRAME, stamp))
        intr = self.world.intrinsics
        self.info_pub.publish(camera_info_msg(intr.k(), intr.width, intr.height, rd.CAMERA_FRAME, stamp))

    def _until(self, condition, while_waiting=lambda: None) -> None:
        """Block until `condition()` holds, checked on the simulation thread after every physics step (under
        the lock), so a fast-forwarded motion stops on the step its condition holds; `while_waiting` runs
        every FEEDBACK_PERIOD s of wall time meanwhile (feedback, cancel requests)."""
        done = threading.Event()
        with self.lock:
            self.watches.append((condition, done))
        self.wake.set()
        while self.running and not done.wait(FEEDBACK_PERIOD):
            while_waiting()

    def _check_watches(self) -> None:
        for watch in list(self.watches):
            condition, done = watch
            if condition():
                self.watches.remove(watch)
                done.set()

    # ---- arm ----------------------------------------------------------------------------------------------
    def _arm_goal(self, _goal) -> GoalResponse:
        return GoalResponse.REJECT if self.busy_arm else GoalResponse.ACCEPT

    def _follow_joint_trajectory(self, handle):
        """control_msgs/FollowJointTrajectory, as a Fetch's arm_controller: INVALID_JOINTS, INVALID_GOAL,
        PATH_TOLERANCE_VIOLATED when the arm hits something, GOAL_TOLERANCE_VIOLATED when it ends off its last
        point (goal_tolerance positions, or TRACKING_TOLERANCE), else SUCCESSFUL."""
        goal, result = handle.request, FollowJointTrajectory.Result()
        codes = FollowJointTrajectory.Result
        tolerances = {t.name: t.position for t in goal.goal_tolerance if t.position > 0}
        unknown = [t.name for t in [*goal.path_tolerance, *goal.goal_tolerance] if t.name not in rd.ARM_JOINTS]
        if goal.multi_dof_trajectory.points or goal.multi_dof_trajectory.joint_names:
            outcome = ArmOutcome(INVALID, "this arm has no multi-DOF joints: multi_dof_trajectory must be empty")
        elif unknown:
            outcome = ArmOutcome(INVALID_JOINTS, f"tolerances for unknown joints {unknown}")
        else:
            goal_tolerance = [tolerances.get(j, TRACKING_TOLERANCE) for j in rd.ARM_JOINTS]
            feedback = FollowJointTrajectory.Feedback(joint_names=list(rd.ARM_JOINTS))

            def report(now: float, _progress: float, desired: np.ndarray, actual: np.ndarray) -> None:
                feedback.header.stamp = time_msg(now)
                feedback.desired.positions, feedback.actual.positions = desired.tolist(), actual.tolist()
                feedback.error.positions = (desired - actual).tolist()
                handle.publish_feedback(feedback)

            outcome = self._run_arm(handle, goal.trajectory, False, goal_tolerance, report)
        result.error_code = {DONE: codes.SUCCESSFUL, INVALID_JOINTS: codes.INVALID_JOINTS, INVALID: codes.INVALID_GOAL,
                             COLLISION: codes.PATH_TOLERANCE_VIOLATED, TRACKING: codes.GOAL_TOLERANCE_VIOLATED,
                             CANCELED: codes.SUCCESSFUL}[outcome.kind]
        result.error_string = outcome.message
        return self._finish(handle, outcome, result)

    def _guarded_move(self, handle):
        """cassl_msgs/ExecuteTrajectory: a trajectory that, with stop_on_contact, stops on the physics step the
        hand touches the table or presses on an object; the result says what the hand touches."""
        goal, result = handle.request, ExecuteTrajectory.Result()
        feedback = ExecuteTrajectory.Feedback()

        def report(_now: float, progress: float, _desired: np.ndarray, _actual: np.ndarray) -> None:
            feedback.progress = progress
            handle.publish_feedback(feedback)

        outcome = self._run_arm(handle, goal.trajectory, goal.stop_on_contact, [TRACKING_TOLERANCE] * 7, report)
        code = ExecuteTrajectory.Goal
        result.error_code = {DONE: code.ERROR_NONE, INVALID_JOINTS: code.ERROR_INVALID_TRAJECTORY,
                             INVALID: code.ERROR_INVALID_TRAJECTORY, COLLISION: code.ERROR_COLLISION,
                             TRACKING: code.ERROR_TRACKING, CANCELED: code.ERROR_NONE}[outcome.kind]
        result.message, result.contact = outcome.message, outcome.contact
        result.final_state = outcome.final_state
        with self.lock:
            result.touched = self.world.hand_touches()
        return self._finish(handle, outcome, result)

    @staticmethod
    def _finish(handle, outcome: ArmOutcome, result):
        if outcome.kind == CANCELED:
            handle.canceled()
        elif outcome.kind == DONE:
            handle.succeed()
        else:
            handle.abort()
        return result

    def _run_arm(self, handle, trajectory, stop_on_contact: bool, goal_tolerance: list[float],
                 report) -> ArmOutcome:
        """Check and follow a JointTrajectory (the one motion both arm actions share); `report(sim time,
        fraction done, desired and actual positions)` publishes feedback every FEEDBACK_PERIOD s of wall time.
        The outcome's final_state is the joint state as the motion ends, read while the arm is still busy: the
        camera, paused in fast-forwarded motions, resumes only after it."""
        self.busy_arm = True
        try:
            outcome = self._follow(handle, trajectory, stop_on_contact, goal_tolerance, report)
            return dataclasses.replace(outcome, final_state=self._joint_state_msg())
        finally:
            self.busy_arm = False

    def _follow(self, handle, trajectory, stop_on_contact: bool, goal_tolerance: list[float],
                report) -> ArmOutcome:
        if sorted(trajectory.joint_names) != sorted(rd.ARM_JOINTS):
            return ArmOutcome(INVALID_JOINTS, f"joint_names must be the 7 arm joints {list(rd.ARM_JOINTS)}, "
                                              f"got {list(trajectory.joint_names)}")
        error, spec = validate_trajectory(trajectory.joint_names, trajectory.points)
        if error:
            return ArmOutcome(INVALID, error)
        with self.lock:
            times, positions = spec
            if times[0] > 0:
                times, positions = [0.0] + times, [self.world.arm_positions()] + positions
            path = JointPath(times, positions)
            error = self._speed_error(path) or self._start_error(path)
            kinematic = (not error and self.kinematic_free_space and not stop_on_contact
                         and self.world.gripper.is_open() and not self.world.hand_touches())
        if error:
            return ArmOutcome(INVALID, error)
        if kinematic:
            touched = self._on_sim_thread(lambda: self.world.move_kinematic(path, KINEMATIC_RESOLUTION))
            if touched:
                return ArmOutcome(COLLISION, f"arm hit something (the {touched}, kinematic free-space motion)")
            return ArmOutcome(DONE, "done (kinematic free-space motion)")
        with self.lock:
            self.world.start_path(path)
            start = self.world.time
        hand = self.world.hand_links
        state = {"contact": False, "status": ""}
        canceled = threading.Event()

        def moving_on() -> bool:  # on the simulation thread, after each step
            touches = self.world.touching_contacts()
            if any(link not in hand for link, _, _ in touches):
                state["status"] = "arm hit something"
            elif touches:
                state["contact"] = True
                if stop_on_contact and (any(body == self.world.table for _, body, _ in touches)
                                        or sum(f for _, _, f in touches) > APPROACH_STOP_FORCE):
                    state["status"] = "stopped on contact"
            if canceled.is_set():
                state["status"] = "canceled"
            if state["status"]:
                self.world.stop_path()
                return True
            return self.world.path_done()

        def on_feedback() -> None:
            if handle.is_cancel_requested:
                canceled.set()
            with self.lock:
                now, actual = self.world.time, np.array(self.world.arm_positions())
            elapsed = now - start
            report(now, min(1.0, elapsed / max(path.duration, 1e-9)), path.sample(elapsed)[0], actual)

        self._until(moving_on, on_feedback)
        contact, status = state["contact"], state["status"]
        if status == "canceled":
            return ArmOutcome(CANCELED, "canceled", contact)
        if status == "arm hit something":
            return ArmOutcome(COLLISION, status, contact)
        if not status:
            end = self.world.steps + round(SETTLE_TIME / TIMESTEP)
            target, tolerance = np.array(positions[-1]), np.array(goal_tolerance)
            self._until(lambda: self.world.steps >= end or
                        np.all(np.abs(np.array(self.world.arm_positions()) - target) < tolerance / 5))
            with self.lock:
                off = np.abs(np.array(self.world.arm_positions()) - target)
            if np.any(off > tolerance):
                j = int(np.argmax(off - tolerance))
                return ArmOutcome(TRACKING, f"final position off by {off[j]:.3f} rad on {rd.ARM_JOINTS[j]}",
                                  contact)
        return ArmOutcome(DONE, status or "done", contact)

    def _start_error(self, path: JointPath) -> str:
        """A path must start where the arm is (within the tracking tolerance), as a real controller checks."""
        off = np.abs(path.positions[0] - np.array(self.world.arm_positions()))
        if off.max() > TRACKING_TOLERANCE:
            j = int(np.argmax(off))
            return (f"the first point is {off[j]:.3f} rad from the arm's position on {rd.ARM_JOINTS[j]} "
                    f"(tolerance {TRACKING_TOLERANCE} rad)")
        return ""

    def _speed_error(self, path: JointPath) -> str:
        for k in range(len(path.times) - 1):
            rate = np.abs(np.diff(path.positions[k:k + 2], axis=0)[0]) / (path.times[k + 1] - path.times[k])
            over = rate > np.asarray(rd.ARM_VELOCITY) * VELOCITY_MARGIN
            if over.any():
                j = int(np.argmax(over))
                return (f"segment {k} needs {rate[j]:.3f} rad/s on {rd.ARM_JOINTS[j]}, limit {rd.ARM_VELOCITY[j]} "
                        "rad/s (timestamps too close)")
        return ""

    def _joint_state_msg(self) -> JointState:
        with self.lock:
            names, pos, vel, eff = self.world.joint_states()
            now = self.world.time
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = time_msg(now)
        return msg

    # ---- gripper: the Robotiq 3-finger driver's interfaces ---------------------------------------------------
    def _change_grasping_mode(self, request, response):
        """robotiq_3f_interfaces/ChangeGraspingMode: set the mode's spread and open the fingers (as the real
        hand re-opens on a mode change); answers when done. No scissor mode here."""
        mode = MODES_OF_ROBOTIQ.get(request.mode.mode)
        if mode is None or self.busy_gripper:
            reason = "the gripper is busy" if mode is not None else (
                f"grasping mode {request.mode.mode} not supported (0 basic, 1 pinch, 2 wide)")
            self.get_logger().error(f"change_grasping_mode: {reason}")
            response.success = False
            return response
        self.busy_gripper = True
        try:
            self._open(mode)
        finally:
            self.busy_gripper = False
        response.success = True
        return response

    def _gripper_goal(self, goal) -> GoalResponse:
        """Refuse a GripperCommand this hand cannot do (named in the log, as the real driver does)."""
        error = validate_gripper_command(goal.command.position, goal.command.max_effort)
        if error or self.busy_gripper:
            self.get_logger().error(f"gripper_cmd: {error or 'the gripper is busy'}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _gripper_cmd(self, handle):
        """control_msgs/GripperCommand, normalised as the Robotiq driver's: position 0 opens in the current
        mode, 1 closes with the grip force max_effort gives (cassl.robot.hand.force_of) and squeezes."""
        command = handle.request.command
        closing = command.position == CLOSED_POSITION
        self.busy_gripper = True
        try:
            if closing:
                self._close(force_of(command.max_effort), handle)
            else:
                self._open(None, handle)
            result = self._gripper_state(GripperCommand.Result(), command.max_effort if closing else 0.0, closing)
        finally:
            self.busy_gripper = False
        handle.succeed()
        return result

    def _gripper_state(self, msg, effort: float, closing: bool):
        """Fill a GripperCommand result or feedback: opening (0 open .. 1 closed, the fingers' mean),
        effort, stalled and reached_goal (open; closed with no finger stopped on something)."""
        with self.lock:
            g = self.world.gripper
            low, high = rd.PROXIMAL_RANGE
            msg.position = float(np.clip((np.mean(g.positions()) - low) / (high - low), 0.0, 1.0))
            msg.effort = float(effort)
            msg.stalled = bool(closing and g.stalled())
            msg.reached_goal = not g.touching() if closing else g.is_open()
        return msg

    def _open(self, mode: int | None, handle=None) -> None:
        """Open the fingers (in `mode`, else the current one): at once when the hand touches nothing and
        `kinematic_free_space` is on, else driven until open."""
        def open_kinematic() -> bool:
            if self.world.gripper.touching():
                return False
            self.world.gripper.reset(self.world.gripper.mode if mode is None else mode)
            return True
        if self.kinematic_free_space and self._on_sim_thread(open_kinematic):
            return
        with self.lock:
            start = self.world.steps
            self.world.gripper.open(mode)
        open_time = min((rd.PROXIMAL_RANGE[1] - rd.PROXIMAL_RANGE[0]) / CLOSE_RATE, 1.0)
        self._until(lambda: (self.world.steps - start) * TIMESTEP > min(GRIPPER_TIMEOUT, open_time),
                    self._gripper_feedback(handle, 0.0, False))

    def _close(self, force: float, handle) -> None:
        """Close with `force` N until every finger stalls (or nothing is left to catch), then squeeze."""
        with self.lock:
            start = self.world.steps
            self.world.gripper.close(force)

        def finished() -> bool:  # on the simulation thread, after each step
            elapsed = (self.world.steps - start) * TIMESTEP
            g = self.world.gripper
            return elapsed > GRIPPER_TIMEOUT or (elapsed > 0.1 and g.stalled()) or (
                min(g.positions()) > TIPS_CROSSED and not g.touching())  # nothing is left to catch

        self._until(finished, self._gripper_feedback(handle, handle.request.command.max_effort, True))
        end = self.world.steps + round(SQUEEZE_TIME / TIMESTEP)
        self._until(lambda: self.world.steps >= end)

    def _gripper_feedback(self, handle, effort: float, closing: bool):
        """What `_until` runs while the fingers move: GripperCommand feedback (none for a mode change)."""
        if handle is None:
            return lambda: None
        return lambda: handle.publish_feedback(self._gripper_state(GripperCommand.Feedback(), effort, closing))

    def _hand_status(self) -> Status:
        """robotiq_3f_interfaces/Status of the hand now (under the lock): per finger its position (0 open ..
        255 closed), current (its motor torque over the most grip force's), the commanded position, and
        OBJECT_DETECTED_CLOSING/OPENING (Gripper.stopped_on_something), MOVING or AT_REQUESTED_POSITION."""
        g, status = self.world.gripper, Status()
        low, high = rd.PROXIMAL_RANGE
        stopped, echo = g.stopped_on_something(), 255 if g.closing else 0
        states = self.world.pb.getJointStates(self.world.robot, [fg.proximal for fg in g.fingers])
        for fg, (angle, rate, _, torque) in zip(g.fingers, states):  # position, velocity, reactions, motor torque
            if fg.name in stopped:
                code = ObjectDetectionStatus.OBJECT_DETECTED_CLOSING if g.closing else (
                    ObjectDetectionStatus.OBJECT_DETECTED_OPENING)
            elif abs(rate) >= STALL_RATE:
                code = ObjectDetectionStatus.MOVING
            else:
                code = ObjectDetectionStatus.AT_REQUESTED_POSITION
            full = FORCE_RANGE[1] * FINGER_SHARE[fg.name] * PROXIMAL_LEVER
            setattr(status, f"finger_{fg.name}_object_detection", ObjectDetectionStatus(status=code))
            setattr(status, f"finger_{fg.name}_position", int(round(255 * np.clip((angle - low) / (high - low), 0, 1))))
            setattr(status, f"finger_{fg.name}_current", int(round(255 * min(1.0, abs(torque) / full))))
            setattr(status, f"finger_{fg.name}_cmd_echo", echo)
        spread_low, spread_high = SPREAD[MODE_PINCH], SPREAD[MODE_WIDE]
        status.scissor_position = int(round(255 * (SPREAD[g.mode] - spread_low) / (spread_high - spread_low)))
        status.scissor_cmd_echo = status.scissor_position
        status.scissor_object_detection.status = ObjectDetectionStatus.AT_REQUESTED_POSITION
        status.mode.mode = ROBOTIQ_MODES[g.mode]
        return status

    # ---- scene --------------------------------------------------------------------------------------------
    def _scene(self, request, response):
        def change() -> None:  # on the simulation thread, under the lock
            self.world.time += TIMESTEP  # a change takes a tick: every frame of the old scene is stamped before it
            if request.command == SceneCommand.Request.PLACE:
                self._place(request, response)
            elif request.command == SceneCommand.Request.CLEAR:
                self.world.clear_objects()
            elif request.command == SceneCommand.Request.RESET:
                self.world.reset()
            else:
                raise ValueError(f"unknown command {request.command} (0 place, 1 clear, 2 reset)")
            self.noise_seed, self.frame_index = request.seed, 0
            # a placement's first frame follows at once; a reset's would be wasted (a trial places at once)
            self.scene_changed = request.command == SceneCommand.Request.PLACE
            response.stamp = time_msg(self.world.time)
            for key, placed in self.world.objects.items():
                pos, orn = self.world.object_pose(placed)
                pose = Pose()
                pose.position.x, pose.position.y, pose.position.z = pos
                pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = orn
                response.object_ids.append(key)
                response.poses.append(pose)

        try:
            self._on_sim_thread(change)
            response.success, response.message = True, "ok"
        except (KeyError, ValueError) as exc:
            response.success, response.message = False, str(exc).strip("'\"")
            response.object_ids, response.poses = [], []
        return response

    def _place(self, request, response) -> None:
        """Put exactly `object_ids` on the table (what was on it is removed), seeded by the request: a PLACE
        sent again after a lost answer gives the same scene, not a second copy. A PLACE of no object
        changes nothing (it answers with the scene)."""
        specs = [objects.get(object_id) for object_id in request.object_ids]
        if request.poses and len(request.poses) != len(specs):
            raise ValueError(f"{len(request.poses)} poses for {len(specs)} objects")
        for pose in request.poses:
            values = [pose.position.x, pose.position.y, pose.orientation.x, pose.orientation.y, pose.orientation.z,
                      pose.orientation.w]
            if not all(math.isfinite(v) for v in values) or abs(np.linalg.norm(values[2:]) - 1) > 1e-3:
                raise ValueError("poses need finite positions and unit quaternions")
        if specs:
            self.world.clear_objects()
        self.world.rng = np.random.default_rng(request.seed)
        for k, spec in enumerate(specs):
            if request.poses:
                pose = request.poses[k]
                o = pose.orientation
                self.world.place(spec, pose.position.x, pose.position.y, orientation=(o.x, o.y, o.z, o.w))
            else:
                self.world.place(spec)

    def destroy_node(self) -> None:
        self.running = False
        if self.thread.is_alive():
            self.thread.join(timeout=5)
        with self.lock:
            self.world.close()
        # rclpy's destroy_node leaves action servers alive, and with them the DDS participant: its /dev/shm
        # segments would outlive the process
        for server in (self.arm_server, self.guarded_server, self.gripper_server):
            if server is not None:
                server.destroy()
        super().destroy_node()
