"""Predators: appear at the fence at random times, walk toward the herd, are driven off once detected.

A predator is *detected* when it is inside a robot's sensor range; it is then driven off (parked outside
the pasture) and credited to the detecting robot(s). A predator that comes within ``reach_distance`` of
any animal has *reached the herd*, which fails the patrol task.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.config import PredatorConfig
from sb3_ranch.envs.herd import length, unit
from sb3_ranch.envs.pasture import Pasture, parked_position


def fence_point(rng: np.random.Generator, size: float, margin: float) -> np.ndarray:
    """A uniformly random point on the pasture boundary, ``margin`` metres inside the fence."""
    side, along = rng.integers(4), rng.uniform(margin, size - margin)
    points = ((along, margin), (size - margin, along), (along, size - margin), (margin, along))
    return np.array(points[side], dtype=np.float64)


class Predators:
    """Schedule and state of ``n`` predators for one episode.

    :param config: predator parameters
    :param n: number of predators in the episode
    :param size: pasture side (m)
    :param rng: the env's ``np_random``
    """

    def __init__(self, config: PredatorConfig, n: int, size: float, rng: np.random.Generator) -> None:
        self.config, self.n, self.size = config, n, size
        self.spawn_time = np.sort(rng.uniform(*config.spawn_window, n))
        self.spawn_pos = np.array([fence_point(rng, size, 2.0) for _ in range(n)]).reshape(n, 2)
        self.active = np.zeros(n, dtype=bool)
        self.spawned = np.zeros(n, dtype=bool)
        self.detected = np.zeros(n, dtype=bool)
        self.reached = np.zeros(n, dtype=bool)

    def spawn_due(self, time: float, pasture: Pasture) -> None:
        """Place every predator whose appearance time has come at its fence point."""
        if self.n == 0:
            return
        due = ~self.spawned & (self.spawn_time <= time)
        for k in np.flatnonzero(due):
            pasture.place_predator(int(k), self.spawn_pos[k])
        self.spawned |= due
        self.active |= due

    def velocities(self, predator_pos: np.ndarray, cattle_pos: np.ndarray) -> np.ndarray:
        """Active predators walk toward the nearest animal; parked ones stand still."""
        if not self.active.any():
            return np.zeros((self.n, 2))
        d = length(predator_pos[:, None, :] - cattle_pos[None, :, :])
        target = cattle_pos[np.argmin(d, axis=1)]
        return unit(target - predator_pos) * self.config.speed * self.active[:, None]

    def detect(self, pasture: Pasture, sensor_range: float) -> np.ndarray:
        """Detect active predators inside a robot's sensor range; drive them off.

        :return: ``(n_robots,)`` number of predators each robot detected this step
        """
        if not self.active.any():
            return np.zeros(pasture.n_robots)
        d = length(pasture.robot_pos[:, None, :] - pasture.predator_pos[None, :, :])
        seen = (d <= sensor_range) & self.active[None, :]
        newly = seen.any(axis=0)
        for k in np.flatnonzero(newly):
            pasture.place_predator(int(k), parked_position(int(k)))
        self.detected |= newly
        self.active &= ~newly
        return seen.sum(axis=1).astype(np.float64)

    def check_reached(self, predator_pos: np.ndarray, cattle_pos: np.ndarray) -> None:
        """Flag active predators that came within ``reach_distance`` of an animal."""
        if not self.active.any():
            return
        d = length(predator_pos[:, None, :] - cattle_pos[None, :, :]).min(axis=1)
        self.reached |= self.active & (d <= self.config.reach_distance)
