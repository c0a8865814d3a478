"""What a person at the console is asked for each placement request, and what their reply means (ROS-free).

The orchestrator's placement step (the `placement` service, cassl_msgs/SceneCommand) asks for an empty
table (CLEAR; RESET also wants the arm home) or for the planned object on the table (PLACE), at the planned
pose when it gives one (a canonical orientation at the workspace's centre), else anywhere in the workspace.
A reply is Enter (done as asked), the id of the object actually put there (the orchestrator then ends the
trial with a clear error: the plan's object was not placed), or `skip` (it cannot be done).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from cassl_base.workcell import COMPASS, WORKSPACE

PLACE, CLEAR, RESET = "place", "clear", "reset"
SKIP = "skip"


@dataclass(frozen=True)
class Pose2D:
    """Where on the table, base_link [m], and the yaw [rad] (clockwise from above is negative)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Answer:
    success: bool
    message: str
    object_ids: tuple[str, ...]


def _orientation(yaw: float) -> str:
    """The yaw in degrees, with its compass name when it is one of the canonical eight."""
    k = round(-yaw / (math.pi / 4)) % 8
    named = f" ({COMPASS[k]})" if abs(math.remainder(yaw + k * math.pi / 4, 2 * math.pi)) < 1e-3 else ""
    return f"turned {math.degrees(yaw):+.0f} deg{named}"


def question(command: str, object_ids: Sequence[str], poses: Sequence[Pose2D]) -> str:
    """The request as one instruction for the person at the table."""
    if command == CLEAR:
        return "Clear the table: take every object off it and out of the hand."
    if command == RESET:
        return "Clear the table: take every object off it and out of the hand, and bring the arm to its home pose."
    (x0, x1), (y0, y1) = WORKSPACE
    where = [f"at x {p.x:.2f} m, y {p.y:+.2f} m from base_link, {_orientation(p.yaw)}" for p in poses] or \
        [f"anywhere in x {x0:.2f}..{x1:.2f} m, y {y0:+.2f}..{y1:+.2f} m from base_link, any orientation"] * \
        len(object_ids)
    items = "; ".join(f"{object_id} {spot}" for object_id, spot in zip(object_ids, where))
    return f"Put on the empty table: {items}."


def answer(command: str, object_ids: Sequence[str], reply: str | None, known: Callable[[str], bool]) -> Answer | None:
    """What `reply` (None: the console's input is closed) means; None when it means nothing (ask again)."""
    wanted = tuple(object_ids) if command == PLACE else ()
    if reply is None:
        return Answer(False, "no one answers at the console (its input is closed)", ())
    reply = reply.strip()
    if reply == "":
        return Answer(True, "done by the operator", wanted)
    if reply == SKIP:
        what = f"place {', '.join(wanted)}" if wanted else "clear the table"
        return Answer(False, f"the operator could not {what}", ())
    if command == PLACE and known(reply):
        return Answer(True, f"the operator put {reply}" + ("" if (reply,) == wanted else " instead"), (reply,))
    return None


def handles(command: str, object_ids: Sequence[str]) -> str:
    """Why a person cannot answer this request ('' when they can): a PLACE of nothing asks where the objects
    are, which only the sim knows (the `scene` judge)."""
    if command == PLACE and not object_ids:
        return "a person cannot report where objects lie: run the orchestrator with judge: sensed"
    return ""
