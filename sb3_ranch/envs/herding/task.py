"""The herding task as the pasture runs it: the pen, the starting scene, how much of the herd is in the pen,
success, and what the episode measured.

:class:`HerdingTask` fills the task hooks of :class:`~sb3_ranch.envs.core.scenario.ScenarioHooks`;
:class:`~sb3_ranch.envs.herding.env.HerdingEnv` (``env.py``, the scenario's documentation) adds what the
robots observe and earn on top of it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_ranch.envs.core.base import RanchParallelEnv
from sb3_ranch.envs.core.config import HerdingRewardConfig, check_range
from sb3_ranch.envs.core.herd import herd_disc
from sb3_ranch.envs.herding.kernels import box_distance_kernel, nearest_mean_distance_kernel


class HerdingTask(RanchParallelEnv[None]):
    """The task hooks of the herding scenario (module docs); the env is :class:`HerdingEnv`."""

    def _configure_task(
        self, pen_size: float, pen_fraction: float, reward: HerdingRewardConfig | None
    ) -> None:
        check_range("pen_size", pen_size, 5.0, 50.0)
        check_range("pen_fraction", pen_fraction, 1e-6, 1.0)
        if reward is not None and not isinstance(reward, HerdingRewardConfig):
            raise ValueError(f"reward must be a HerdingRewardConfig or None, got {type(reward).__name__}")
        self.pen_size, self.pen_fraction = pen_size, pen_fraction
        self.reward_config = reward or HerdingRewardConfig()
        self.task_obs_dim = 5
        self.task_state_dim = 4

    def _place_landmarks(self) -> None:
        size = self.world.size
        corner = self.np_random.integers(2, size=2)  # (0|1, 0|1): which corner holds the pen
        low = corner * (size - self.pen_size)
        self.pen_low, self.pen_high = low, low + self.pen_size
        self.pen_centre = low + self.pen_size / 2.0

    def _initial_positions(self) -> tuple[np.ndarray, np.ndarray]:
        rng, size = self.np_random, self.world.size
        herd_centre = rng.uniform(0.35 * size, 0.65 * size, 2)
        angle = rng.uniform(0, 2 * np.pi, self.n_robots)
        ring = rng.uniform(15.0, 25.0, self.n_robots)
        robots = herd_centre + ring[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        return np.clip(robots, 2.0, size - 2.0), herd_disc(self.np_random, self.n_cattle, herd_centre)

    def _reset_task(self) -> None:
        self._update_task()

    def _update_task(self) -> None:
        """Herd in the pen: ``in_pen_fraction`` and success (the reward terms read the state, no events)."""
        distances = np.empty(self.n_cattle)
        inside = box_distance_kernel(self.pasture.cattle_pos, self.pen_low, self.pen_high, distances)
        self.in_pen_fraction = inside / self.n_cattle
        self.succeeded = self.in_pen_fraction >= self.pen_fraction

    def pen_distances(self) -> np.ndarray:
        """``(n_cattle,)`` distance (m) of every animal centre to the pen square (0 inside)."""
        out = np.empty(self.n_cattle)
        box_distance_kernel(self.pasture.cattle_pos, self.pen_low, self.pen_high, out)
        return out

    def herd_pen_distance(self) -> float:
        """Mean pen distance of the ``ceil(pen_fraction * n_cattle)`` animals nearest to the pen: 0 exactly
        when the success rule holds (eq. (10)'s herd-to-pen distance, taken per animal so that the
        stragglers the success rule counts are in it)."""
        need = math.ceil(self.pen_fraction * self.n_cattle - 1e-9)
        return nearest_mean_distance_kernel(self.pasture.cattle_pos, self.pen_low, self.pen_high, need)

    def _task_state(self) -> np.ndarray:
        half = self.world.size / 2.0
        pen = [self.pen_size / self.world.size, self.in_pen_fraction]
        return np.concatenate([(self.pen_centre - half) / half, pen])

    def _task_metrics(self) -> dict[str, Any]:
        return {"herd_in_pen_fraction": self.in_pen_fraction}

    def _task_load(self) -> float:
        return self.n_cattle / 10  # the herd moves as a flock: one target per ten animals

    def _render_targets(self) -> list[tuple]:
        return [("rect", self.pen_low, self.pen_high, (60, 110, 200), 3)]
