"""`sim_world`: the PyBullet world as Fetch-like ROS 2 drivers (camera, joint states, arm, gripper, scene, clock).

One simulation thread builds the world (and its EGL context), renders, and advances the physics one 240 Hz step at a
time, `real_time_factor` times as fast as the wall clock (0: as fast as it can); with `fast_forward_motions`, as
fast as it can while an arm or gripper goal runs: then the camera pauses (a frame costs more than the motion) and
its period starts again when the goal ends (no frame is owed for the skipped time), and joint states and clock keep
their rates per wall second instead of per sim second. Placing objects restarts the camera's schedule: the first
frame of the new scene follows at once. The depth noise of the k-th frame after a scene command (place, clear,
reset) is drawn from (the command's seed, k), so the same scene gives the same frames whatever came before. Every
stamp is sim time, published on `clock` (/clock in the root namespace). Action and service callbacks only set
commands and wait for conditions the simulation thread checks after every step; every PyBullet call runs under one
lock (handlers/shared_world.py). The interfaces are one handler each over that world, in handlers/:
arm_controller.py (the arm's FollowJointTrajectory and guarded_move), gripper_driver.py (the Robotiq driver's),
head_camera.py and scene_service.py (/sim/scene and placement); this node reads the parameters, wires them and runs
the loop that steps the physics and publishes the joint states, the wrist's force and the clock. With
`pause_between_goals`, physics is stepped only while an arm or gripper goal runs (placements settle inside their own
call): between goals the scene is at rest, the clock follows the wall clock and nothing is stepped, so a trial's
physics depends only on its commands, never on how long other nodes took. With `kinematic_free_space`, free-space
motions skip the dynamics: an arm trajectory without stop_on_contact while the gripper is open and the hand touches
nothing is followed by setting the joints along it (every robot link checked against the table and objects at each
point), and a gripper OPEN while the hand touches nothing sets the fingers open in the mode's spread (what the sim's
own fast trial does). With `sim_services` false it serves only what a real robot offers (arm, hand, camera, joint
states, the hand's force on `wrist_wrench` as a wrist force sensor's) and `placement`, the placement step a person
answers on a real robot: no /sim/scene, no guarded_move (the guarded_move node then serves it as on a real arm).
Topics, actions and units: see docs/sim.md.
"""

from __future__ import annotations

import math
import threading
import time

from geometry_msgs.msg import WrenchStamped
from rclpy._rclpy_pybind11 import RCLError
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from cassl_base import description as rd
from cassl_base.errors import ConfigError
from cassl_base.ros_time import time_msg
from cassl_sim import objects
from cassl_sim.handlers.arm_controller import ArmController
from cassl_sim.handlers.gripper_driver import GripperDriver
from cassl_sim.handlers.head_camera import HeadCamera
from cassl_sim.handlers.scene_service import SceneService
from cassl_sim.handlers.shared_world import SharedWorld
from cassl_sim.world import SimWorld

IDLE_WAKE = 0.05  # s (wall): longest sleep of the paused simulation thread between its streams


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
        kinematic_free_space = bool(p("kinematic_free_space", False).value)
        depth_noise = bool(p("depth_noise", True).value)
        sim_services = bool(p("sim_services", True).value)
        use_egl = bool(p("use_egl", True).value)
        initial = [str(v) for v in p("initial_objects", [""]).value if v]
        if self.real_time_factor < 0 or not 0 < self.camera_rate <= 60 or self.joint_state_rate <= 0 \
                or self.clock_rate <= 0:
            raise ConfigError("real_time_factor >= 0, camera_rate in (0, 60], joint_state_rate and clock_rate > 0")
        self.shared = SharedWorld(self.seed, kinematic_free_space)
        group = ReentrantCallbackGroup()
        self.camera = HeadCamera(self, self.shared, depth_noise)
        self.joint_pub = self.create_publisher(JointState, "joint_states", 10)
        self.wrench_pub = self.create_publisher(WrenchStamped, "wrist_wrench", 10)
        self.clock_pub = self.create_publisher(Clock, "clock", 10)
        self.arm = ArmController(self, self.shared, group, guarded=sim_services)
        self.gripper = GripperDriver(self, self.shared, group)
        self.scene = SceneService(self, self.shared, group, sim_services)
        for object_id in initial:
            objects.get(object_id)  # unknown ids fail here, before the world starts
        ready = threading.Event()
        self.thread = threading.Thread(target=self._loop, args=(use_egl, initial, ready), name="sim_world",
                                       daemon=True)
        self.thread.start()
        ready.wait()
        self.get_logger().info(f"sim_world up (seed {self.seed}, EGL {self.shared.world.egl}, "
                               f"real_time_factor {self.real_time_factor})")

    # ---- simulation loop ----------------------------------------------------------------------------------
    def _loop(self, use_egl: bool, initial: list[str], ready: threading.Event) -> None:
        # The world is built here: an EGL context belongs to the thread that made it, and this one renders.
        with self.shared.lock:
            self.shared.world = SimWorld(self.seed, use_egl=use_egl)
            for object_id in initial:
                self.shared.world.place(objects.get(object_id))
        ready.set()
        frames = Schedule(self.camera_rate)
        streams = (frames, Schedule(self.joint_state_rate), Schedule(self.clock_rate))
        wall0, sim0 = time.monotonic(), self.shared.world.time
        goals_ended = 0
        while self.shared.running and self.context.ok():
            if self.shared.run_sim_calls():  # a placement's settling stepped the physics: pace from here
                wall0, sim0 = time.monotonic(), self.shared.world.time
            if self.shared.goals_ended != goals_ended:  # a goal ended (a kinematic one inside a single sim call)
                goals_ended = self.shared.goals_ended
                if self.fast_forward_motions:  # no frame is owed for the skipped time: the period starts now
                    frames.sent(self.shared.world.time, time.monotonic())
            if self.shared.scene_changed:
                frames.restart()
                self.shared.scene_changed = False
            if self.pause_between_goals and not self.shared.watches:  # no goal is waiting on physics
                wall0, sim0 = self._idle(streams, wall0, sim0)
                continue
            fast = self.fast_forward_motions and self.shared.moving
            now, wall = self.shared.world.time, time.monotonic()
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
        with self.shared.lock:
            self.shared.world.time = max(self.shared.world.time, sim0 + (wall - wall0) * rate)
            now = self.shared.world.time
        due = [stream.due(now, wall, False) for stream in streams]
        if any(due):
            try:
                due[0] = self._tick(*due, step=False)
            except RCLError:
                self.shared.running = False
                return wall0, sim0
            for stream, was_due in zip(streams, due):
                if was_due:
                    stream.sent(now, wall)
        wait = min(max(0.0, (stream.next_sim - now) / rate) for stream in streams)
        self.shared.wake.wait(min(wait, IDLE_WAKE))
        self.shared.wake.clear()
        return wall0, sim0

    def _tick(self, camera: bool, joints: bool, clock: bool, step: bool = True) -> bool:
        """Publish what is due (stamped with the sim time before the step), then one physics step. Returns
        whether a frame went out: none while fast-forwarding a goal, decided under the lock, as a goal that
        started since the loop looked is already moving (a frame then would shift later frames' noise)."""
        frame = None
        with self.shared.lock:
            now = self.shared.world.time
            camera = camera and not (self.fast_forward_motions and self.shared.moving)
            if clock:
                self.clock_pub.publish(Clock(clock=time_msg(now)))
            if joints:
                self._publish_joints(now)
                self.gripper.status_pub.publish(self.gripper.hand_status())
            if camera:
                frame = self.camera.render()
            if step:
                self.shared.world.step()
                self.shared.check_watches()
        if frame is not None:
            self.camera.publish(frame, now)
        return camera

    def _publish_joints(self, now: float) -> None:
        names, pos, vel, eff = self.shared.world.joint_states()
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = time_msg(now)
        self.joint_pub.publish(msg)
        wrench = WrenchStamped()
        wrench.header.stamp, wrench.header.frame_id = msg.header.stamp, rd.BASE_FRAME
        force = wrench.wrench.force
        force.x, force.y, force.z = (float(f) for f in self.shared.world.hand_force())
        self.wrench_pub.publish(wrench)

    def destroy_node(self) -> None:
        self.shared.running = False
        if self.thread.is_alive():
            self.thread.join(timeout=5)
        with self.shared.lock:
            self.shared.world.close()
        # rclpy's destroy_node leaves action servers alive, and with them the DDS participant: its /dev/shm
        # segments would outlive the process
        for server in (self.arm.server, self.arm.guarded_server, self.gripper.server):
            if server is not None:
                server.destroy()
        super().destroy_node()
