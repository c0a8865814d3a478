"""One grasp trial in physics: approach, close, lift, (shake), judge (ROS-free).

Given a TCP goal pose in base_link, a mode and a force:
1. IK for the goal and the pre-grasp (PRE_GRASP_DISTANCE back along the approach axis); none: unreachable.
2. Move to the pre-grasp: in full mode along a joint path from where the arm is, with the arm's motors; in
   fast mode the arm is set there kinematically (the free-space part of the planner's path touches nothing,
   so only its end matters). A pre-grasp touching the table is a collision. From here on both modes are
   the same: the arm's motors track every contact-rich motion.
3. Approach along a straight Cartesian line (IK waypoints) at APPROACH_SPEED, stopping where the hand
   touches the table or presses on the object (a guarded move, the arm's stop-on-contact); the grasp goes
   on from there (after backing off TABLE_BACKOFF from the table, as a guarded move releases its contact:
   the open fingers first swing down as they close). An arm link touching the table or object: collision.
4. Close with mode and force until the fingers stall; no finger on the object: missed (decided as soon as
   every fingertip has swept past the palm's centre line without touching it).
5. Lift LIFT_HEIGHT straight up, hold (and with `shake`, roll the wrist back and forth), then judge: success
   when the object is still touched by a finger and off the table; otherwise slipped.
Fingers and objects are always dynamic. Everything draws from the world's seeded RNG. (A kinematic
approach/lift, resetting the arm joints every step, was tried and rejected: bullet loses the fingers'
friction on a teleported hand and grasps that hold under the motors slip.)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from cassl_base import grasp_pose
from cassl_base.hand import validate_command
from cassl_base.motion import APPROACH_SPEED, HOLD_TIME, LIFT_HEIGHT, LIFT_SPEED, TABLE_BACKOFF
from cassl_base.workcell import TABLE_HEIGHT
from cassl_sim.world import TIMESTEP, JointPath, PlacedObject, SimWorld

SUCCESS, MISSED, SLIPPED, COLLISION, UNREACHABLE = "success", "missed", "slipped", "collision", "unreachable"
OUTCOME_CODES = {SUCCESS: 0, MISSED: 1, SLIPPED: 2, COLLISION: 3, UNREACHABLE: 4}  # GraspTrial.OUTCOME_*
APPROACH_STOP_FORCE = 15.0  # N, summed hand-object normal force that stops the approach
CLOSE_TIMEOUT = 2.0  # s
SQUEEZE_TIME = 0.1  # s after the fingers stall
SHAKE_TIME = 1.0  # s
SHAKE_AMPLITUDE = 0.5  # rad of wrist roll
SHAKE_FREQUENCY = 1.5  # Hz
LINE_WAYPOINTS = 3
TIPS_CROSSED = 0.6  # rad: proximal angle where the fingertips have passed the palm's centre line


@dataclass
class TrialResult:
    """What happened in one trial."""

    success: bool
    outcome: str  # success / missed / slipped / collision / unreachable
    detail: str = ""
    fingers_on_object: list[str] = field(default_factory=list)  # after closing
    finger_positions: list[float] = field(default_factory=list)  # proximal angles after closing [rad]
    object_lift: float = 0.0  # how far the object rose [m]
    sim_time: float = 0.0  # simulated seconds
    wall_time: float = 0.0

    @property
    def outcome_code(self) -> int:
        return OUTCOME_CODES[self.outcome]


def _line_path(world: SimWorld, start_q, start, end, quaternion, speed: float) -> JointPath | None:
    """Joint path moving the TCP on a straight line start -> end at `speed` (None if IK fails on the way)."""
    waypoints, q = [list(start_q)], list(start_q)
    for s in np.linspace(0, 1, LINE_WAYPOINTS)[1:]:
        q = world.ik(np.asarray(start) + s * (np.asarray(end) - start), quaternion, seed_q=q)
        if q is None:
            return None
        waypoints.append(q)
    duration = float(np.linalg.norm(np.asarray(end) - start)) / speed
    times = np.linspace(0, duration, LINE_WAYPOINTS)
    slowest = JointPath.through(waypoints).duration
    return JointPath(times * max(1.0, slowest / duration), waypoints)


def _run(world: SimWorld, path: JointPath, stop=None) -> str:
    """Step along a path; returns '' or the reason `stop()` gave."""
    world.start_path(path)
    while not world.path_done():
        world.step()
        if stop is not None:
            reason = stop()
            if reason:
                world.stop_path()
                return reason
    world.stop_path()
    return ""


def run_trial(world: SimWorld, target: PlacedObject, position, quaternion, mode: int, force: float,
              fast: bool = True, shake: bool = False) -> TrialResult:
    """Run one grasp of `target` with the TCP goal pose (base_link) and gripper mode/force."""
    wall0, sim0 = time.perf_counter(), world.time
    error = validate_command(mode, force)
    if error:
        raise ValueError(error)
    position = np.asarray(position, dtype=float)
    approach = grasp_pose.approach_axis(quaternion)
    pre = position - approach * grasp_pose.PRE_GRASP_DISTANCE

    def result(outcome: str, detail: str = "", **kw) -> TrialResult:
        return TrialResult(outcome == SUCCESS, outcome, detail, sim_time=world.time - sim0,
                           wall_time=time.perf_counter() - wall0, **kw)

    q_goal = world.ik(position, quaternion)
    q_pre = world.ik(pre, quaternion, seed_q=q_goal) if q_goal is not None else None
    if q_goal is None or q_pre is None:
        return result(UNREACHABLE, "no IK solution for the " + ("grasp" if q_goal is None else "pre-grasp") + " pose")
    world.gripper.reset(mode)
    if fast:
        world.set_arm(q_pre)
        world.hold_arm(q_pre)
    else:
        _run(world, JointPath.through([world.arm_positions(), q_pre], 0.8))
    if world.in_collision(q_pre):
        return result(COLLISION, "pre-grasp pose touches the table")
    body = target.body

    def approach_stop() -> str:
        table = world.robot_contacts(world.table)
        contacts = world.robot_contacts(body)
        if any(link not in world.hand_links for link, _ in table + contacts):
            return "arm hit the " + ("table" if table else "object") + " on approach"
        if table or sum(f for _, f in contacts) > APPROACH_STOP_FORCE:
            return "stop"
        return ""

    tcp_now = world.tcp_pose()[0]
    line = _line_path(world, world.arm_positions(), tcp_now, position, quaternion, APPROACH_SPEED)
    if line is None:
        return result(UNREACHABLE, "no IK solution along the approach line")
    reason = _run(world, line, approach_stop)
    if reason and reason != "stop":
        return result(COLLISION, reason)
    if world.robot_contacts(world.table):  # stopped on the table: back off so the fingertips can sweep
        tcp_now = world.tcp_pose()[0]
        back = _line_path(world, world.arm_positions(), tcp_now, tcp_now - approach * TABLE_BACKOFF, quaternion,
                          APPROACH_SPEED)
        if back is not None:
            _run(world, back)

    world.gripper.close(force, mode)
    steps = 0
    while steps * TIMESTEP < CLOSE_TIMEOUT:
        world.step()
        steps += 1
        if steps * TIMESTEP > 0.1 and world.gripper.stalled():
            break
        if steps % 12 == 0 and min(world.gripper.positions()) > TIPS_CROSSED and not world.gripper.touching(body):
            break  # every fingertip has swept past the palm's centre line untouched: nothing left to catch
    world.step(int(SQUEEZE_TIME / TIMESTEP))
    fingers = sorted(world.gripper.touching(body))
    positions = world.gripper.positions()
    if not fingers:
        return result(MISSED, "no finger touches the object after closing", finger_positions=positions)

    z0 = world.object_pose(target)[0][2]
    q_now = world.arm_positions()
    tcp_now = world.tcp_pose()[0]
    lift = _line_path(world, q_now, tcp_now, tcp_now + np.array([0, 0, LIFT_HEIGHT]), quaternion, LIFT_SPEED)
    if lift is None:  # no straight lift: raise the shoulder instead
        q_up = list(q_now)
        q_up[1] -= 0.3
        lift = JointPath.through([q_now, q_up], 0.3)
    _run(world, lift)
    world.step(int(HOLD_TIME / TIMESTEP))
    if shake:
        q_top = np.array(world.arm_positions())
        n = int(SHAKE_TIME / TIMESTEP)
        times = np.arange(1, n + 1) * TIMESTEP
        waypoints = np.repeat(q_top[None], n, axis=0)
        waypoints[:, 6] += SHAKE_AMPLITUDE * np.sin(2 * math.pi * SHAKE_FREQUENCY * times)
        _run(world, JointPath(np.concatenate([[0.0], times]), np.vstack([q_top, waypoints])))
        world.step(int(HOLD_TIME / TIMESTEP))
    lifted = world.object_pose(target)[0][2] - z0
    held = bool(world.gripper.touching(body))
    bottom = world.object_bounds(target)[0][2]
    kw = {"fingers_on_object": fingers, "finger_positions": positions, "object_lift": lifted}
    if held and bottom > TABLE_HEIGHT + 0.5 * LIFT_HEIGHT:
        return result(SUCCESS, **kw)
    return result(SLIPPED, "object lost during " + ("lift or shake" if shake else "lift"), **kw)
