"""The sim's head camera driver (ROS-free): the next RGB-D frame of the physics' world, its depth noise of the
k-th frame after a scene command drawn from (the command's seed, k), so the same scene gives the same frames
whatever came before. handlers/head_camera.py publishes its frames; the in-process robot reads them."""

from __future__ import annotations

import numpy as np

from cassl_base.camera import Intrinsics
from cassl_sim.camera import Frame
from cassl_sim.drivers.physics import Physics


class CameraDriver:
    """Renders the head camera's frames."""

    def __init__(self, physics: Physics, depth_noise: bool = True) -> None:
        self.physics, self.depth_noise = physics, depth_noise

    @property
    def intrinsics(self) -> Intrinsics:
        return self.physics.world.intrinsics

    def render(self) -> Frame:
        """The next frame (under the lock; in the graph, on the simulation thread)."""
        p = self.physics
        rng = np.random.default_rng([p.noise_seed, p.frame_index])
        p.frame_index += 1
        return p.world.render(noise=self.depth_noise, rng=rng)
