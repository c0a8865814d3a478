"""The one PyBullet world the sim's interface handlers share, stepped by the node's simulation thread (the
graph's drivers.physics.Physics).

Every PyBullet call runs under `lock`. Scene changes run on the simulation thread (`on_sim_thread`: bodies
created off it never reach the EGL renderer). A goal waits with `until` for a condition the simulation thread
checks after every physics step, so a fast-forwarded motion stops on the step its condition holds.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable

from cassl_sim.drivers.physics import Physics

FEEDBACK_PERIOD = 0.05  # s (wall) between action feedback messages


class SharedWorld(Physics):
    """The world (built on the simulation thread), its lock and the handlers' shared state."""

    def __init__(self, seed: int, kinematic_free_space: bool) -> None:
        super().__init__(seed, kinematic_free_space)
        self.sim_calls: queue.SimpleQueue = queue.SimpleQueue()  # work that must run on the simulation thread
        self.watches: list = []  # (condition, Event) pairs checked after every step (until)
        self.wake = threading.Event()  # a paused simulation thread has work: a sim call or a goal
        self.running = True

    def run_sim_calls(self) -> bool:
        """On the simulation thread: run the queued calls (scene changes); returns whether there were any."""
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

    def on_sim_thread(self, call: Callable):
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

    def until(self, condition: Callable[[], bool], while_waiting: Callable[[], None] = lambda: None) -> None:
        """Block until `condition()` holds, checked on the simulation thread after every physics step (under
        the lock); `while_waiting` runs every FEEDBACK_PERIOD s of wall time meanwhile (feedback, cancel
        requests)."""
        done = threading.Event()
        with self.lock:
            self.watches.append((condition, done))
        self.wake.set()
        while self.running and not done.wait(FEEDBACK_PERIOD):
            while_waiting()

    def check_watches(self) -> None:
        """On the simulation thread, under the lock, after a step: release the goals whose condition holds."""
        for watch in list(self.watches):
            condition, done = watch
            if condition():
                self.watches.remove(watch)
                done.set()
