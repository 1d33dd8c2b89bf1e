"""Greedy evaluation on a PettingZoo ``ParallelEnv`` and the paper's metrics over its episodes.

A trained model acts for every robot from that robot's own observation (parameter sharing): at each step
the robots' observations are stacked into one batch and passed to ``model.predict(batch,
deterministic=True)`` once. The scripted heuristic acts through ``make_heuristic(task).act(env, obs)``.
Each episode is played by :func:`sb3_ranch.envs.episodes.run_episode`, the package's one episode loop,
whose :class:`~sb3_ranch.envs.episodes.EpisodeResult` lists the per-episode metrics; :func:`summarize`
turns a run's episodes into the numbers of the paper's table.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.episodes import EpisodeResult, Policy, run_episode
from sb3_ranch.envs.heuristics import make_heuristic


def model_policy(model: BaseAlgorithm, deterministic: bool = True) -> Policy:
    """A :data:`~sb3_ranch.envs.episodes.Policy` acting with an SB3 model for every robot in one batched
    ``predict``.

    :param model: a trained SB3 model of the env's action mode
    :param deterministic: greedy actions (``False``: the model's own exploration, e.g. DQN's epsilon)
    """

    def act(env: ParallelEnv, observations: dict[str, np.ndarray]) -> dict[str, Any]:
        agents = list(observations)
        batch = np.stack([observations[agent] for agent in agents])
        actions, _ = model.predict(batch, deterministic=deterministic)
        return dict(zip(agents, actions, strict=True))

    return act


def heuristic_policy(task: str) -> Policy:
    """The scripted controller of ``task`` as a :data:`Policy`.

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    """
    return make_heuristic(task).act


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
