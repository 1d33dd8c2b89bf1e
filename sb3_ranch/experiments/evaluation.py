"""Greedy evaluation episodes on a PettingZoo ``ParallelEnv`` and the paper's metrics.

A trained model acts for every robot from that robot's own observation (parameter sharing): at each step
the robots' observations are stacked into one batch and passed to ``model.predict(batch,
deterministic=True)`` once. The scripted heuristic acts through ``make_heuristic(task).act(env, obs)``.

Per episode (read from the robots' ``infos`` at the episode end, keys of docs/development.md):

- ``success``: the env's ``is_success``;
- ``team_return``: the sum over robots of each robot's episode return (the vector env's ``team_return``);
- ``completion_time`` (s): the env's ``completion_time``; the table's TCT averages it over *successful*
  episodes only (a failed episode has no completion time);
- ``path_length`` (m): ``team_path_length``, the mean over robots of each robot's path (the paper's PL);
- ``collisions``: the sum over robots of each robot's ``collisions``;
- ``task_metrics``: every other numeric end-of-episode info (``coverage``, ``animals_escaped``, ...),
  averaged over robots;
- optionally the trajectory: every robot's position at every step, ``(steps + 1, n_robots, 2)`` in metres,
  and the herd at the start and the end, ``(2, n_cattle, 2)``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.heuristics import make_heuristic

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
    """Metrics of one evaluation episode (see the module docstring)."""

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


def model_policy(model: BaseAlgorithm) -> Policy:
    """A :data:`Policy` acting greedily with an SB3 model for every robot in one batched ``predict``.

    :param model: a trained SB3 model of the env's action mode
    """

    def act(env: ParallelEnv, observations: dict[str, np.ndarray]) -> dict[str, Any]:
        agents = list(observations)
        actions, _ = model.predict(np.stack([observations[agent] for agent in agents]), deterministic=True)
        return dict(zip(agents, actions, strict=True))

    return act


def heuristic_policy(task: str) -> Policy:
    """The scripted controller of ``task`` as a :data:`Policy`.

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    """
    return make_heuristic(task).act


def robot_positions(env: ParallelEnv) -> np.ndarray:
    """Every robot's position ``(n_robots, 2)`` in metres, read from the env's pasture."""
    return np.array(env.unwrapped.pasture.robot_pos, dtype=float)


def herd_positions(env: ParallelEnv) -> np.ndarray:
    """Every animal's position ``(n_cattle, 2)`` in metres."""
    return np.array(env.unwrapped.pasture.cattle_pos, dtype=float)


def scene_at_reset(task: str, env_kwargs: Mapping[str, Any], seed: int) -> list[tuple]:
    """The landmarks (waypoints, area, pen: :meth:`RanchEnv.scene`) of the episode reset with ``seed``.

    Rebuilt from the seed rather than stored: a reset is deterministic, so this also serves result files
    written before scenes existed.

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    :param env_kwargs: the run's env kwargs
    :param seed: seed of the episode's reset
    """
    env = make_parallel_env(task, **dict(env_kwargs))
    env.reset(seed=seed)
    scene = env.unwrapped.scene()
    env.close()
    return scene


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
    seed: int,
    record_trajectory: bool = False,
    on_step: Callable[[ParallelEnv], None] | None = None,
) -> EpisodeResult:
    """Play one episode to its end (terminated or truncated) and return its metrics.

    :param env: a ranch ``ParallelEnv`` (any ``render_mode``).
    :param policy: maps ``(env, observations)`` to one action per robot.
    :param seed: seed of the episode's ``reset``.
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


def evaluate(
    env: ParallelEnv, policy: Policy, n_episodes: int, seed: int, n_trajectories: int = 0
) -> list[EpisodeResult]:
    """Run ``n_episodes`` greedy episodes with seeds ``seed, seed + 1, ...``.

    :param n_trajectories: record the robots' trajectories of the first that many episodes.
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    return [
        run_episode(env, policy, seed + i, record_trajectory=i < n_trajectories) for i in range(n_episodes)
    ]


def _nanmean(values: Sequence[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def timesteps_to_success(curve: Sequence[Mapping[str, float]], threshold: float = 0.8) -> float:
    """Sample efficiency: the timesteps of the first learning-curve point whose greedy success rate is
    ``>= threshold`` (``nan`` if none reaches it, or there is no curve).

    :param curve: learning-curve points with ``timesteps`` and ``success_rate`` (in [0, 1])
    :param threshold: success rate to reach
    """
    for point in curve:
        if point["success_rate"] >= threshold:
            return float(point["timesteps"])
    return float("nan")


def summarize(episodes: Sequence[EpisodeResult]) -> dict[str, float]:
    """A run's metrics over its evaluation episodes: the numbers of the paper's table.

    ``success_rate`` in [0, 1]; ``completion_time`` over successful episodes only (``nan`` if none).
    """
    successes = [e for e in episodes if e.success]
    task_keys = sorted({key for e in episodes for key in e.task_metrics})
    summary = {
        "success_rate": float(np.mean([e.success for e in episodes])),
        "team_return": float(np.mean([e.team_return for e in episodes])),
        "completion_time": _nanmean([e.completion_time for e in successes]),
        "path_length": float(np.mean([e.path_length for e in episodes])),
        "collisions": float(np.mean([e.collisions for e in episodes])),
        "episode_length": float(np.mean([e.length for e in episodes])),
        "n_episodes": float(len(episodes)),
    }
    summary.update(
        {f"task/{key}": _nanmean([e.task_metrics.get(key, np.nan) for e in episodes]) for key in task_keys}
    )
    return summary
