"""Predators: appear at the fence at random times, walk toward the herd, are driven off once detected.

A predator is *detected* when it is inside a robot's sensor range; it is then driven off (parked outside
the pasture) and credited to the detecting robot(s). A predator that comes within ``reach_distance`` of
any animal has *reached the herd*, which fails the patrol task.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.core.config import PredatorConfig
from sb3_ranch.envs.core.pasture import Pasture, parked_position
from sb3_ranch.envs.core.step_kernels import predator_velocity_kernel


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
        self._n_spawned = 0  # spawn_time is sorted: the first _n_spawned predators have appeared (or more)

    def spawn_due(self, time: float, pasture: Pasture) -> None:
        """Place every predator whose appearance time has come at its fence point."""
        if self._n_spawned >= self.n or self.spawn_time[self._n_spawned] > time:
            return
        due = ~self.spawned & (self.spawn_time <= time)
        for k in np.flatnonzero(due):
            pasture.place_predator(int(k), self.spawn_pos[k])
        self.spawned |= due
        self.active |= due
        self._n_spawned = int(np.cumprod(self.spawned).sum())  # leading spawned predators

    def velocities(
        self, predator_pos: np.ndarray, cattle_pos: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Active predators walk toward the nearest animal; parked ones stand still.

        :param out: where to write the velocities ``(n, 2)`` (default: a new array)
        :return: the velocities (``out``)
        """
        out = np.empty((self.n, 2)) if out is None else out
        if not self.n:  # a scenario without predators: nothing to move, every control step
            return out
        if np.count_nonzero(self.active):  # = active.any(), cheaper; the kernel writes every row
            predator_velocity_kernel(predator_pos, cattle_pos, self.active, self.config.speed, out)
        else:
            out[:] = 0.0
        return out

    def drive_off(self, pasture: Pasture, newly: np.ndarray) -> None:
        """Park the predators just detected (``newly``, bool ``(n,)``; the env's task update marks them
        detected and inactive) outside the pasture."""
        for k in np.flatnonzero(newly):
            pasture.place_predator(int(k), parked_position(int(k)))
