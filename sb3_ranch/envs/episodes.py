"""The one episode loop of the package: a policy plays a ranch ``ParallelEnv`` to the episode's end.

Greedy evaluation (:mod:`sb3_ranch.experiments.evaluation`), the scripted-heuristic benchmark
(:func:`sb3_ranch.envs.heuristics.run_episodes`) and ``sb3-ranch zoo enjoy`` (:mod:`sb3_ranch.zoo.enjoy`)
all play their episodes with :func:`run_episode`; it lives here, below ``experiments/`` and ``zoo/``, so
that the envs' own heuristic benchmark can use it without importing upward.

A :data:`Policy` maps ``(env, observations)`` to one action per robot: a trained model acting for every
robot from its own observation (``evaluation.model_policy``), or a scripted controller's ``act``.

Per episode (read from the robots' ``infos`` at the episode end, keys of docs/development.md):

- ``success``: the env's ``is_success``;
- ``team_return``: the sum over robots of each robot's episode return (the vector env's ``team_return``);
- ``completion_time`` (s): the env's ``completion_time``; the table's TCT averages it over *successful*
  episodes only (a failed episode has no completion time);
- ``path_length`` (m): ``team_path_length``, the mean over robots of each robot's path (the paper's PL);
- ``collisions``: the sum over robots of each robot's ``collisions`` (the env's ``team_collisions``);
- ``task_metrics``: every other numeric end-of-episode info (``coverage``, ``animals_escaped``, ...),
  averaged over robots;
- optionally the trajectory: every robot's position at every step, ``(steps + 1, n_robots, 2)`` in metres,
  and the herd at the start and the end, ``(2, n_cattle, 2)``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv

__all__ = ["EpisodeResult", "Policy", "herd_positions", "robot_positions", "run_episode"]

Policy = Callable[[ParallelEnv, dict[str, np.ndarray]], dict[str, Any]]

#: end-of-episode info keys with a column of their own (everything else numeric goes to task_metrics).
_CORE_KEYS = frozenset(
    {
        "is_success",
        "completion_time",
        "path_length",
        "team_path_length",
        "collisions",
        "team_collisions",
        "reward_terms",
    }
)


@dataclass(frozen=True)
class EpisodeResult:
    """Metrics of one episode (see the module docstring)."""

    success: bool
    team_return: float
    length: int
    completion_time: float
    path_length: float
    collisions: float
    task_metrics: Mapping[str, float] = field(default_factory=dict)
    trajectory: np.ndarray | None = None
    herd: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the trajectory as nested lists)."""
        data = asdict(self)
        data["task_metrics"] = dict(self.task_metrics)
        for key in ("trajectory", "herd"):
            value = getattr(self, key)
            data[key] = None if value is None else np.round(value, 3).tolist()
        return data


def robot_positions(env: ParallelEnv) -> np.ndarray:
    """Every robot's position ``(n_robots, 2)`` in metres, read from the env's pasture."""
    return np.array(env.unwrapped.pasture.robot_pos, dtype=float)


def herd_positions(env: ParallelEnv) -> np.ndarray:
    """Every animal's position ``(n_cattle, 2)`` in metres."""
    return np.array(env.unwrapped.pasture.cattle_pos, dtype=float)


def _end_metrics(infos: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    robot_infos = list(infos.values())
    first = robot_infos[0]
    extra: dict[str, list[float]] = {}
    for info in robot_infos:
        for key, value in info.items():
            if key not in _CORE_KEYS and isinstance(value, int | float | bool | np.number | np.bool_):
                extra.setdefault(key, []).append(float(value))
    return {
        "success": bool(first.get("is_success", False)),
        "completion_time": float(first.get("completion_time", float("nan"))),
        "path_length": float(
            first.get("team_path_length", np.mean([i.get("path_length", 0.0) for i in robot_infos]))
        ),
        "collisions": float(sum(info.get("collisions", 0) for info in robot_infos)),
        "task_metrics": {key: float(np.mean(values)) for key, values in extra.items()},
    }


def run_episode(
    env: ParallelEnv,
    policy: Policy,
    seed: int | None,
    record_trajectory: bool = False,
    on_step: Callable[[ParallelEnv], None] | None = None,
) -> EpisodeResult:
    """Play one episode to its end (terminated or truncated) and return its metrics.

    :param env: a ranch ``ParallelEnv`` (any ``render_mode``).
    :param policy: maps ``(env, observations)`` to one action per robot.
    :param seed: seed of the episode's ``reset``; ``None`` continues the env's own generator (the next
        episode of a game, as a vector env's automatic reset plays it).
    :param record_trajectory: also return every robot's position at every step.
    :param on_step: called with the env after the reset and after every step (e.g. to grab frames).
    """
    observations, _ = env.reset(seed=seed)
    team_return, steps = 0.0, 0
    positions = [robot_positions(env)] if record_trajectory else None
    herd_start = herd_positions(env) if record_trajectory else None
    if on_step is not None:
        on_step(env)
    while True:
        observations, rewards, terminations, truncations, infos = env.step(policy(env, observations))
        team_return += float(sum(rewards.values()))
        steps += 1
        if positions is not None:
            positions.append(robot_positions(env))
        if on_step is not None:
            on_step(env)
        if all(terminations[a] or truncations[a] for a in terminations):
            break
    trajectory = None if positions is None else np.stack(positions)
    herd = None if herd_start is None else np.stack([herd_start, herd_positions(env)])
    metrics = _end_metrics(infos)
    return EpisodeResult(team_return=team_return, length=steps, trajectory=trajectory, herd=herd, **metrics)
