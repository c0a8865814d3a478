"""Caller's retries against scripted servers (no DDS): an action goal that times out is retried only after its
cancel is answered and the goal has ended, as a server running one goal at a time needs; a service that never
answers, and a goal that is always refused, end in one clear exception."""

from __future__ import annotations

import threading
import time

import pytest

pytest.importorskip("rclpy")
from rclpy.task import Future  # noqa: E402

from cassl.orchestrator.calls import Caller  # noqa: E402
from cassl.orchestrator.failures import NodeTimeout, Rejected  # noqa: E402


def _done(value) -> Future:
    future = Future()
    future.set_result(value)
    return future


class _Result:
    def __init__(self, value) -> None:
        self.result = value


class OneGoalServer:
    """An action server that runs one goal at a time: the first goal hangs until it is cancelled, which takes
    `cancel_delay` s to answer and end; a goal sent while another runs is rejected."""

    _action_name = "/arm"

    def __init__(self, cancel_delay: float) -> None:
        self.cancel_delay, self.busy, self.goals, self.events = cancel_delay, False, 0, []

    def server_is_ready(self) -> bool:
        return True

    def send_goal_async(self, goal) -> Future:
        self.goals += 1
        accepted = not self.busy
        self.events.append(("goal", accepted))
        self.busy = self.busy or accepted
        return _done(_Handle(self, accepted, hangs=self.goals == 1))


class _Handle:
    def __init__(self, server: OneGoalServer, accepted: bool, hangs: bool) -> None:
        self.server, self.accepted, self.hangs = server, accepted, hangs
        self.result = Future()

    def get_result_async(self) -> Future:
        if not self.hangs:
            self.server.busy = False
            self.result.set_result(_Result("done"))
        return self.result

    def cancel_goal_async(self) -> Future:
        cancel = Future()

        def end() -> None:
            self.server.events.append(("cancelled", True))
            self.server.busy = False
            cancel.set_result(object())
            self.result.set_result(_Result("cancelled"))

        threading.Timer(self.server.cancel_delay, end).start()
        return cancel


def test_a_timed_out_goal_is_retried_once_its_cancel_is_answered_and_it_has_ended():
    server = OneGoalServer(cancel_delay=0.15)
    start = time.monotonic()
    assert Caller(timeout=0.2, retries=1).action(server, object()) == "done"
    assert server.events == [("goal", True), ("cancelled", True), ("goal", True)]
    assert time.monotonic() - start >= 0.35  # the try's timeout, then the cancel's answer


def test_a_goal_refused_every_time_is_rejected_and_a_silent_service_times_out():
    server = OneGoalServer(cancel_delay=0.0)
    server.busy = True  # another client's goal runs
    with pytest.raises(Rejected, match="goal rejected"):
        Caller(timeout=0.2, retries=2).action(server, object())
    assert server.events == [("goal", False)] * 3

    class Silent:
        srv_name = "/planner/plan"

        def service_is_ready(self) -> bool:
            return True

        def call_async(self, request) -> Future:
            return Future()

        def remove_pending_request(self, future) -> None:
            pass

    with pytest.raises(NodeTimeout, match="/planner/plan: no answer within 0.1 s \\(2 tries\\)"):
        Caller(timeout=0.1, retries=1).service(Silent(), object())
