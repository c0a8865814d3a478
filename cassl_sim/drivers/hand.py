"""The sim's hand driver (ROS-free): the Robotiq-like 3-finger hand of the physics' world: its mode, open,
close (until every finger stalls or nothing is left to catch, then a squeeze), its state and its status in the
Robotiq driver's terms (robotiq_3f_interfaces/Status, as data). handlers/gripper_driver.py serves it as the
Robotiq driver's interfaces; the in-process robot calls it directly."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cassl_base import description as rd
from cassl_base.hand import FORCE_RANGE, MODE_PINCH, MODE_WIDE, ROBOTIQ_MODES, SPREAD
from cassl_sim.drivers.physics import Physics
from cassl_sim.gripper import CLOSE_RATE, FINGER_SHARE, PROXIMAL_LEVER, STALL_RATE
from cassl_sim.world import TIMESTEP
from robotiq_3f_interfaces.msg import ObjectDetectionStatus, Status

GRIPPER_TIMEOUT = 2.5  # s (sim) for a close or open to finish
SQUEEZE_TIME = 0.15  # s after the fingers stall
STALL_AFTER = 0.1  # s of closing before a stall counts
TIPS_CROSSED = 0.6  # rad: proximal angle where the fingertips have passed the palm's centre line


@dataclass(frozen=True)
class HandState:
    """GripperCommand's view of the hand: opening (0 open .. 1 closed, the fingers' mean), effort, stalled and
    reached_goal (open; closed with no finger stopped on something)."""

    position: float
    effort: float
    stalled: bool
    reached_goal: bool


class HandDriver:
    """The hand over the physics' world; each command is one gripper goal."""

    def __init__(self, physics: Physics) -> None:
        self.physics = physics

    def set_mode(self, mode: int) -> None:
        """The mode's spread, the fingers opened (as the real hand re-opens on a mode change)."""
        with self.physics.goal("gripper"):
            self._open(mode)

    def open(self, while_waiting: Callable[[], None] = lambda: None) -> None:
        """Open the fingers in the current mode."""
        with self.physics.goal("gripper"):
            self._open(None, while_waiting)

    def close(self, force: float, while_waiting: Callable[[], None] = lambda: None) -> None:
        """Close with `force` N until every finger stalls (or nothing is left to catch), then squeeze."""
        p = self.physics
        with p.goal("gripper"):
            with p.lock:
                start = p.world.steps
                p.world.gripper.close(force)

            def finished() -> bool:  # after each step
                elapsed = (p.world.steps - start) * TIMESTEP
                g = p.world.gripper
                return elapsed > GRIPPER_TIMEOUT or (elapsed > STALL_AFTER and g.stalled()) or (
                    min(g.positions()) > TIPS_CROSSED and not g.touching())  # nothing is left to catch

            p.until(finished, while_waiting)
            end = p.world.steps + round(SQUEEZE_TIME / TIMESTEP)
            p.until(lambda: p.world.steps >= end)

    def _open(self, mode: int | None, while_waiting: Callable[[], None] = lambda: None) -> None:
        """Open the fingers (in `mode`, else the current one): at once when the hand touches nothing and
        `kinematic_free_space` is on, else driven until open."""
        p = self.physics

        def open_kinematic() -> bool:
            if p.world.gripper.touching():
                return False
            p.world.gripper.reset(p.world.gripper.mode if mode is None else mode)
            return True
        if p.kinematic_free_space and p.on_sim_thread(open_kinematic):
            return
        with p.lock:
            start = p.world.steps
            p.world.gripper.open(mode)
        open_time = min((rd.PROXIMAL_RANGE[1] - rd.PROXIMAL_RANGE[0]) / CLOSE_RATE, 1.0)
        p.until(lambda: (p.world.steps - start) * TIMESTEP > min(GRIPPER_TIMEOUT, open_time), while_waiting)

    def state(self, effort: float, closing: bool) -> HandState:
        """The hand now, as a GripperCommand result or feedback says it."""
        with self.physics.lock:
            g = self.physics.world.gripper
            low, high = rd.PROXIMAL_RANGE
            return HandState(float(np.clip((np.mean(g.positions()) - low) / (high - low), 0.0, 1.0)), float(effort),
                             bool(closing and g.stalled()), not g.touching() if closing else g.is_open())

    def status(self) -> Status:
        """robotiq_3f_interfaces/Status of the hand now (call under the lock): per finger its position (0 open ..
        255 closed), current (its motor torque over the most grip force's), the commanded position, and
        OBJECT_DETECTED_CLOSING/OPENING (Gripper.stopped_on_something), MOVING or AT_REQUESTED_POSITION."""
        world = self.physics.world
        g, status = world.gripper, Status()
        low, high = rd.PROXIMAL_RANGE
        stopped, echo = g.stopped_on_something(), 255 if g.closing else 0
        states = world.pb.getJointStates(world.robot, [fg.proximal for fg in g.fingers])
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
