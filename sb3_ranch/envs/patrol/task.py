"""The patrol task as the pasture runs it: the waypoints, the starting scene, which targets are open, success
and failure, and what the episode measured.

:class:`PatrolTask` fills the task hooks of :class:`~sb3_ranch.envs.core.scenario.ScenarioHooks`;
:class:`~sb3_ranch.envs.patrol.env.PatrolEnv` (``env.py``, the scenario's documentation) adds what the
robots observe and earn on top of it.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from sb3_ranch.envs.core.base import RanchParallelEnv
from sb3_ranch.envs.core.config import PatrolRewardConfig, check_int, check_range
from sb3_ranch.envs.core.geometry import length
from sb3_ranch.envs.core.herd import herd_disc
from sb3_ranch.envs.patrol.kernels import open_targets_kernel, patrol_update_kernel, target_distances_kernel

GUARD_RADIUS = 15.0  # once every target is done, "closer to the target" means toward this ring (m)


def spaced_points(rng: np.random.Generator, n: int, low: float, high: float, spacing: float) -> np.ndarray:
    """``n`` random points in ``[low, high]^2`` at least ``spacing`` apart (spacing relaxed if crowded)."""
    points: list[np.ndarray] = []
    while len(points) < n:
        for _ in range(200):
            p = rng.uniform(low, high, 2)
            if all(np.linalg.norm(p - q) >= spacing for q in points):
                points.append(p)
                break
        else:
            spacing *= 0.8
    return np.array(points)


class PatrolEvents(NamedTuple):
    """What one control step did, for the reward terms of the same step (``(n_robots,)`` each)."""

    progress: np.ndarray  # decrease of the distance to the nearest target open before the step (m)
    new_waypoints: np.ndarray  # unvisited waypoints the robot reached
    new_detections: np.ndarray  # predators the robot detected first


class PatrolTask(RanchParallelEnv[PatrolEvents]):
    """The task hooks of the patrol scenario (module docs); the env is :class:`PatrolEnv`."""

    def _configure_task(
        self, n_waypoints: int, n_predators: int, waypoint_radius: float, reward: PatrolRewardConfig | None
    ) -> None:
        check_int("n_waypoints", n_waypoints, 1, 20)
        check_int("n_predators", n_predators, 0, 10)
        check_range("waypoint_radius", waypoint_radius, 0.5, 20.0)
        if reward is not None and not isinstance(reward, PatrolRewardConfig):
            raise ValueError(f"reward must be a PatrolRewardConfig or None, got {type(reward).__name__}")
        self.n_waypoints, self.n_predators, self.waypoint_radius = n_waypoints, n_predators, waypoint_radius
        self.reward_config = reward or PatrolRewardConfig()
        self.task_obs_dim = 3 * n_waypoints + 3 * n_predators
        self.task_state_dim = 3 * n_waypoints + 2 * n_predators
        self._no_features = np.zeros((max(n_waypoints, n_predators), 0))

    def _place_landmarks(self) -> None:
        size = self.world.size
        self.waypoints = spaced_points(self.np_random, self.n_waypoints, 0.1 * size, 0.9 * size, 15.0)

    def _initial_positions(self) -> tuple[np.ndarray, np.ndarray]:
        rng, size = self.np_random, self.world.size
        centre = rng.uniform(0.35 * size, 0.65 * size, 2)
        base = centre + rng.uniform(-1.0, 1.0, 2) * 0.1 * size
        robots = base + np.stack(
            [np.arange(self.n_robots) * 2.0 - self.n_robots + 1.0, np.zeros(self.n_robots)], 1
        )
        return robots, herd_disc(self.np_random, self.n_cattle, centre)

    def _reset_task(self) -> None:
        self.visited = np.zeros(self.n_waypoints, dtype=bool)
        self.detected_by = np.zeros(self.n_robots)
        p, n_targets = self.pasture, self.n_waypoints + self.n_predators
        self._dist = np.empty((self.n_robots, n_targets))  # robots to waypoints, then predators (scratch)
        target_distances_kernel(p.robot_pos, self.waypoints, p.predator_pos, self._dist)
        self._open, self._target_dist = self._open_targets(self._dist)
        self._newly_detected = np.zeros(self.n_predators, dtype=bool)  # scratch of _update_task

    def _open_targets(self, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The open targets (a mask over waypoints + predators: unvisited waypoints and active, undetected
        predators) and every robot's distance to its nearest one (see module docs)."""
        is_open, nearest = np.empty(dist.shape[1], dtype=bool), np.empty(self.n_robots)
        if not open_targets_kernel(dist, self.visited, self.predators.active, is_open, nearest):
            nearest = self._guard_ring_distance()
        return is_open, nearest

    def _guard_ring_distance(self) -> np.ndarray:
        """With no target open, "closer to the target" means closer to the herd's guard ring."""
        return np.maximum(length(self.pasture.robot_pos - self.herd_centre) - GUARD_RADIUS, 0.0)

    def _update_task(self) -> PatrolEvents:
        p, m, predators = self.pasture, self.n_robots, self.predators
        nearest, progress, target_dist = np.empty(m), np.empty(m), np.empty(m)
        new_waypoints, new_detections = np.empty(m, dtype=np.int64), np.empty(m)
        # distances to the targets; progress toward the ones that were open before this step (a predator
        # appearing is no progress); the waypoints reached become visited; predators detected or at the herd
        was_open, now_open, n_detected, failed, all_done = patrol_update_kernel(
            p.robot_pos, self.waypoints, p.predator_pos, p.cattle_pos, self.waypoint_radius,
            self.world.sensor_range, predators.config.reach_distance, self.visited, predators.active,
            predators.detected, predators.reached, self.detected_by, self._open, self._dist,
            self._target_dist, nearest, progress, target_dist, new_waypoints, self._newly_detected,
            new_detections,
        )  # fmt: skip
        if not was_open:
            progress = self._target_dist - self._guard_ring_distance()
        if n_detected:
            predators.drive_off(p, self._newly_detected)
        self.failed = failed
        self.succeeded = not failed and all_done
        self._target_dist = target_dist if now_open else self._guard_ring_distance()
        return PatrolEvents(progress, new_waypoints, new_detections)

    def _task_state(self) -> np.ndarray:
        half = self.world.size / 2.0
        flags = [self.visited, self.predators.active, self.predators.detected]
        return np.concatenate(
            [((self.waypoints - half) / half).ravel(), *(f.astype(np.float64) for f in flags)]
        )

    def _task_metrics(self) -> dict[str, Any]:
        return {
            "coverage": float(self.visited.mean()),
            "waypoints_visited": int(self.visited.sum()),
            "predators_detected": int(self.predators.detected.sum()),
            "predators_total": int(self.n_predators),
            "predator_reached_herd": bool(self.failed),
        }

    def _task_load(self) -> float:
        return self.n_waypoints + self.n_predators

    def _render_targets(self) -> list[tuple]:
        out: list[tuple] = []
        for wp, done in zip(self.waypoints, self.visited, strict=True):
            out.append(("circle", wp, self.waypoint_radius, (60, 160, 60) if done else (230, 140, 30), 2))
        return out
