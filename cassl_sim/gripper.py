"""Control model of the Robotiq-3-finger-like adaptive gripper (ROS-free).

Three two-link fingers: A on one side of the palm, B and C opposite on a spread axis. The mode sets the
spread of B and C (pinch: converging so their tips meet A's in a fingertip pinch; basic: parallel; wide:
diverging for large or long objects). Closing drives each proximal joint at the fingertip speed
`CLOSE_SPEED` (110 mm/s) with a torque limit that makes the finger press with the commanded grip force;
the distal joint stays locked to its proximal phalanx until the proximal phalanx touches something or
reaches its limit, then curls on under its own force limit: the under-actuated wrap of the real gripper.
In pinch mode the distal joints stay straight (fingertip grasps only).

Force model: the commanded grip force F (15-60 N) is the squeeze across the object: finger A presses with
F, fingers B and C with F/2 each, converted to joint torques at nominal contact lever arms.
"""

from __future__ import annotations

from dataclasses import dataclass

from cassl_base import description as rd
from cassl_base.hand import FORCE_RANGE, MODE_BASIC, MODE_PINCH, SPREAD

CLOSE_SPEED = 0.110  # m/s at the fingertip
CLOSE_RATE = CLOSE_SPEED / rd.FINGER_LENGTH  # rad/s of the proximal joint
PROXIMAL_LEVER = 0.6 * rd.FINGER_LENGTH  # m, nominal contact point for the force -> torque conversion
DISTAL_LEVER = 0.5 * rd.DISTAL[0]
FINGER_SHARE = {"a": 1.0, "b": 0.5, "c": 0.5}
SPREAD_TORQUE = 30.0  # N*m, holds the mode
OPEN_TORQUE = 10.0
STALL_RATE = 0.05  # rad/s: a proximal joint slower than this is stalled
STOPPED_SHORT = 0.05  # rad: a closing finger stalled this far before its limit is blocked by something
CONTACT_DISTANCE = 0.001  # m: contact-manifold points farther apart than this do not touch


@dataclass
class _Finger:
    name: str
    spread: int  # joint index, -1 for finger A
    proximal: int
    distal: int
    proximal_link: int
    distal_link: int
    wrapping: bool = False


class Gripper:
    """Drives the gripper joints of `body` in the pybullet client `pb` (a BulletClient)."""

    def __init__(self, pb, body: int, joint_index: dict[str, int]) -> None:
        self.pb, self.body = pb, body
        self.fingers = []
        for f in rd.FINGERS:
            names = rd.FINGER_JOINTS[f]
            prox, dist = joint_index[names.proximal], joint_index[names.distal]
            self.fingers.append(_Finger(f, joint_index[names.spread] if names.spread else -1, prox, dist, prox, dist))
        self.links = {i for fg in self.fingers for i in (fg.proximal_link, fg.distal_link)}
        self.mode = MODE_BASIC
        self.force = FORCE_RANGE[0]
        self.closing = False

    def reset(self, mode: int = MODE_BASIC) -> None:
        """Teleport to open in `mode` (scene resets only)."""
        self.mode, self.closing = mode, False
        for fg in self.fingers:
            if fg.spread >= 0:
                self.pb.resetJointState(self.body, fg.spread, SPREAD[mode])
            self.pb.resetJointState(self.body, fg.proximal, rd.FINGER_OPEN)
            self.pb.resetJointState(self.body, fg.distal, 0.0)
        self.open(mode)

    def open(self, mode: int | None = None) -> None:
        """Command the fingers open (and the spread for `mode`)."""
        if mode is not None:
            self.mode = mode
        self.closing = False
        for fg in self.fingers:
            fg.wrapping = False
            self._hold(fg.proximal, rd.FINGER_OPEN, OPEN_TORQUE)
            self._hold(fg.distal, 0.0, OPEN_TORQUE)
        self._set_spread()

    def close(self, force: float, mode: int | None = None) -> None:
        """Start closing with grip force `force` [N]; call update() every physics step."""
        if mode is not None:
            self.mode = mode
        self.force, self.closing = float(force), True
        self._set_spread()
        for fg in self.fingers:
            fg.wrapping = False
            torque = self.force * FINGER_SHARE[fg.name] * PROXIMAL_LEVER
            self.pb.setJointMotorControl2(self.body, fg.proximal, self.pb.VELOCITY_CONTROL,
                                          targetVelocity=CLOSE_RATE, force=torque)
            self._hold(fg.distal, 0.0, torque)

    def update(self) -> None:
        """Advance the under-actuation logic: release a distal joint once its proximal phalanx is blocked."""
        if not self.closing or self.mode == MODE_PINCH:
            return
        for fg in self.fingers:
            if fg.wrapping:
                continue
            angle = self.pb.getJointState(self.body, fg.proximal)[0]
            blocked = angle >= rd.PROXIMAL_RANGE[1] - 0.02 or self._touches(fg.proximal_link)
            if blocked:
                fg.wrapping = True
                torque = self.force * FINGER_SHARE[fg.name] * DISTAL_LEVER
                self.pb.setJointMotorControl2(self.body, fg.distal, self.pb.VELOCITY_CONTROL,
                                              targetVelocity=CLOSE_RATE * 1.5, force=torque)

    def is_open(self, tolerance: float = 0.05) -> bool:
        """Commanded open and every proximal phalanx within `tolerance` rad of its open angle."""
        return not self.closing and all(abs(a - rd.FINGER_OPEN) < tolerance for a in self.positions())

    def stalled(self) -> bool:
        """True when every proximal phalanx has stopped (closed on something or at its limit)."""
        return all(abs(self.pb.getJointState(self.body, fg.proximal)[1]) < STALL_RATE for fg in self.fingers)

    def positions(self) -> list[float]:
        """Proximal phalanx angles [rad] of fingers A, B, C."""
        return [self.pb.getJointState(self.body, fg.proximal)[0] for fg in self.fingers]

    def touching(self, other: int | None = None) -> set[str]:
        """Names of the fingers ('a', 'b', 'c') touching body `other` (any body when None)."""
        out = set()
        for fg in self.fingers:
            for link in (fg.proximal_link, fg.distal_link):
                if self._touches(link, other):
                    out.add(fg.name)
                    break
        return out

    def stopped_on_something(self) -> set[str]:
        """Fingers a Robotiq hand would report as stopped on an object: touching something, or closing and
        stalled STOPPED_SHORT or more before the closed limit (blocked, as a real finger short of its command)."""
        out = self.touching()
        if self.closing:
            for fg in self.fingers:
                angle, rate = self.pb.getJointState(self.body, fg.proximal)[:2]
                if abs(rate) < STALL_RATE and angle < rd.PROXIMAL_RANGE[1] - STOPPED_SHORT:
                    out.add(fg.name)
        return out

    def _touches(self, link: int, other: int | None = None) -> bool:
        kwargs = {"bodyA": self.body, "linkIndexA": link}
        if other is not None:
            kwargs["bodyB"] = other
        return any(c[8] < CONTACT_DISTANCE for c in self.pb.getContactPoints(**kwargs))

    def _set_spread(self) -> None:
        for fg in self.fingers:
            if fg.spread >= 0:
                self._hold(fg.spread, SPREAD[self.mode], SPREAD_TORQUE)

    def _hold(self, joint: int, target: float, torque: float) -> None:
        self.pb.setJointMotorControl2(self.body, joint, self.pb.POSITION_CONTROL, targetPosition=target,
                                      force=torque, positionGain=0.5, velocityGain=1.0)
