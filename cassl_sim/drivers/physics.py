"""How the sim's drivers reach the one PyBullet world, two ways (ROS-free).

Every PyBullet call runs under `lock`. A driver that must wait on the physics (a motion, a close) calls
`until(condition)`: the condition is checked after every physics step, so a motion stops on the step its
condition holds. Scene changes go through `on_sim_thread` (in the graph, bodies created off the simulation
thread never reach its EGL renderer). `SteppedPhysics` is the in-process robot's: the caller's thread steps the
world itself while it waits. The graph's is handlers/shared_world.SharedWorld: a simulation thread steps, the
ROS handlers wait. Both keep the same bookkeeping (the parts running a goal, the camera's noise draw).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from cassl_sim.world import SimWorld


class Physics:
    """The world, its lock and what the drivers share about it."""

    def __init__(self, seed: int, kinematic_free_space: bool) -> None:
        self.world: SimWorld | None = None
        self.lock = threading.Lock()
        self.kinematic_free_space = kinematic_free_space
        self.busy: set[str] = set()  # the parts ("arm", "gripper") running a goal
        self.goals_ended = 0  # goals ended so far (a counter: two goals ending at once cannot lose one)
        self.scene_changed = False  # objects were placed: the camera's first frame of the new scene is due at once
        self.noise_seed, self.frame_index = seed, 0  # frame k after a scene command: noise from (seed, k)

    @property
    def moving(self) -> bool:
        """Whether an arm or gripper goal runs."""
        return bool(self.busy)

    @contextmanager
    def goal(self, part: str) -> Iterator[None]:
        """While a goal of `part` ("arm" or "gripper") runs: `moving` holds, and its end counts in `goals_ended`."""
        self.busy.add(part)
        try:
            yield
        finally:
            self.busy.discard(part)
            self.goals_ended += 1

    def until(self, condition: Callable[[], bool], while_waiting: Callable[[], None] = lambda: None) -> None:
        """Step until `condition()` holds (checked under the lock after every step); `while_waiting` runs now
        and then meanwhile where another thread steps (feedback, cancel requests)."""
        raise NotImplementedError

    def on_sim_thread(self, call: Callable):
        """Run `call` where the world is stepped, under the lock; its result or its exception."""
        raise NotImplementedError


class SteppedPhysics(Physics):
    """The world stepped by the thread that waits on it: one robot in one process, no simulation thread."""

    def __init__(self, world: SimWorld, seed: int = 0, kinematic_free_space: bool = True) -> None:
        super().__init__(seed, kinematic_free_space)
        self.world = world

    def until(self, condition: Callable[[], bool], while_waiting: Callable[[], None] = lambda: None) -> None:
        while True:
            with self.lock:
                self.world.step()
                if condition():
                    return

    def on_sim_thread(self, call: Callable):
        with self.lock:
            return call()
