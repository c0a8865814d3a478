"""Service and action calls made from a worker thread while the node's executor spins elsewhere.

Every call waits on its future with a timeout per try and is retried; a node that never answers raises
NodeTimeout. An action goal whose result does not come is cancelled, and the next try is sent once the cancel
is answered and the goal has ended. (A response can be lost, e.g. the first call right after service_is_ready(): the try
times out, the pending request is dropped and the call is sent again.) A Caller's `interrupted` check
(a node of the graph was respawned) ends a wait at once with Interrupted.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from rclpy.action import ActionClient
from rclpy.client import Client
from rclpy.task import Future

from cassl.orchestrator.failures import Interrupted, NodeTimeout, Rejected


class SafeActionClient(ActionClient):
    """An ActionClient whose goal, result and cancel requests may be sent from any thread.

    rclpy 7.1's ActionClient sends a request and only then files its sequence number; a response the
    executor takes in between is dropped ("Ignoring unexpected goal response") and its future never
    completes. Here sending and filing happen under one lock that the executor's handling of responses
    also takes."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._requests_lock = threading.RLock()

    def send_goal_async(self, goal, feedback_callback=None, goal_uuid=None):
        with self._requests_lock:
            return super().send_goal_async(goal, feedback_callback, goal_uuid)

    def _get_result_async(self, goal_handle):
        with self._requests_lock:
            return super()._get_result_async(goal_handle)

    def _cancel_goal_async(self, goal_handle):
        with self._requests_lock:
            return super()._cancel_goal_async(goal_handle)

    async def execute(self, taken_data):
        with self._requests_lock:
            await super().execute(taken_data)


def wait_future(future: Future, timeout: float, interrupted: Callable[[], bool] | None = None) -> bool:
    """Block until the future is done (True) or `timeout` seconds pass (False); Interrupted when
    `interrupted()` turns true meanwhile (checked every 0.25 s)."""
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    if interrupted is None:
        return done.wait(timeout)
    deadline = time.monotonic() + timeout
    while not done.wait(max(0.0, min(0.25, deadline - time.monotonic()))):
        if interrupted():
            raise Interrupted("a node was respawned during the call")
        if time.monotonic() >= deadline:
            return False
    return True


def _wait_until(ready, timeout: float, interrupted: Callable[[], bool] | None = None) -> bool:
    deadline = time.monotonic() + timeout
    while not ready():
        if interrupted is not None and interrupted():
            raise Interrupted("a node was respawned while waiting for a server")
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


@dataclass
class Caller:
    """Calls with `timeout` seconds per try and `retries` further tries."""

    timeout: float
    retries: int
    interrupted: Callable[[], bool] | None = None

    def service(self, client: Client, request, timeout: float | None = None):
        """The service's response; NodeTimeout after every try timed out."""
        timeout = timeout or self.timeout
        for _ in range(self.retries + 1):
            if not _wait_until(client.service_is_ready, timeout, self.interrupted):
                continue
            future = client.call_async(request)
            if wait_future(future, timeout, self.interrupted):
                return future.result()
            client.remove_pending_request(future)
        raise NodeTimeout(f"{client.srv_name}: no answer within {timeout:g} s ({self.retries + 1} tries)")

    def action(self, client: ActionClient, goal, timeout: float | None = None):
        """The action's result message; NodeTimeout or Rejected after every try failed."""
        timeout = timeout or self.timeout
        name = client._action_name
        rejected = False
        for _ in range(self.retries + 1):
            if not _wait_until(client.server_is_ready, timeout, self.interrupted):
                continue
            sent = client.send_goal_async(goal)
            if not wait_future(sent, timeout, self.interrupted):
                continue
            handle = sent.result()
            if not handle.accepted:
                rejected = True
                time.sleep(0.1)
                continue
            result = handle.get_result_async()
            if wait_future(result, timeout, self.interrupted):
                return result.result().result
            self._cancel(handle, result, timeout)
        if rejected:
            raise Rejected(f"{name}: goal rejected ({self.retries + 1} tries)")
        raise NodeTimeout(f"{name}: no result within {timeout:g} s ({self.retries + 1} tries)")

    def _cancel(self, handle, result: Future, timeout: float) -> None:
        """Cancel a goal whose result did not come, then wait for the cancel's answer and the goal's end, at most
        `timeout` s each: a server that runs one goal at a time refuses a new one until the old has ended."""
        if wait_future(handle.cancel_goal_async(), timeout, self.interrupted):
            wait_future(result, timeout, self.interrupted)
