"""Greedy evaluation on a PettingZoo ``ParallelEnv`` and the paper's metrics over its episodes.

A trained model acts for every robot from that robot's own observation (parameter sharing): at each step
the robots' observations are stacked into one batch and passed to ``model.predict(batch,
deterministic=True)`` once. The scripted heuristic acts through ``make_heuristic(task).act(env, obs)``.
Each episode is played by :func:`sb3_ranch.envs.episodes.run_episode`, the package's one episode loop,
whose :class:`~sb3_ranch.envs.episodes.EpisodeResult` lists the per-episode metrics; :func:`summarize`
turns a run's episodes into the numbers of the paper's table.

**Two returns.** ``team_return`` sums the reward the run was trained on (the env's ``reward_mode``);
``paper_return`` sums the paper's reward terms (eqs. (8)-(10), ``reward_mode="paper"``), each robot its
own. For a run on the paper's reward they are the same number; for a run on the shaped reward (or on the
team's, ``common_reward``) each evaluation episode is replayed, action for action, on a copy of the env that
pays the paper's reward (:func:`paper_reward_env`): the two reward modes share every dynamic and random
draw, so the replay is the same episode (checked: same length, success and path length) scored the
paper's way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.episodes import EpisodeResult, Policy, run_episode
from sb3_ranch.envs.heuristics import make_heuristic
from sb3_ranch.envs.scripted import make_controller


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


def heuristic_policy(task: str, controller: str = "heuristic") -> Policy:
    """A scripted controller of ``task`` as a :data:`Policy`.

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    :param controller: ``"heuristic"`` (the true-state controller) or one of
        :func:`sb3_ranch.envs.scripted.make_controller` (``"greedy"``, ``"claim"``, ``"follower"``)
    """
    return (make_heuristic(task) if controller == "heuristic" else make_controller(controller, task)).act


#: the episode's paper-term return (eqs. (8)-(10)), kept in ``EpisodeResult.task_metrics`` under this key
PAPER_RETURN = "paper_return"


def paper_reward_env(task: str, env_kwargs: Mapping[str, Any]) -> ParallelEnv:
    """A ``ParallelEnv`` like the run's evaluation env but paying the paper's reward (eqs. (8)-(10)), to
    rescore shaped-reward episodes (:func:`evaluate` leaves it unused when the run's env pays it already).

    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    :param env_kwargs: the run's env kwargs
    """
    # each robot's own paper terms: a run on the team's summed reward is scored robot by robot like any other
    return make_parallel_env(task, **{**dict(env_kwargs), "reward_mode": "paper", "common_reward": False})


def _recording(policy: Policy, actions: list[dict[str, Any]]) -> Policy:
    """``policy``, appending every joint action it takes to ``actions``."""

    def act(env: ParallelEnv, observations: dict[str, np.ndarray]) -> dict[str, Any]:
        actions.append(policy(env, observations))
        return actions[-1]

    return act


def _replaying(actions: Sequence[dict[str, Any]]) -> Policy:
    """The joint actions of a recorded episode, in order, whatever the observations."""
    remaining = iter(actions)
    return lambda env, observations: next(remaining)


def _play(
    env: ParallelEnv, policy: Policy, seed: int, record_trajectory: bool, paper_env: ParallelEnv | None
) -> EpisodeResult:
    """One episode with its paper-term return in ``task_metrics[PAPER_RETURN]`` (module docs)."""
    if env.unwrapped.reward_mode == "paper" and not env.unwrapped.common_reward:
        episode = run_episode(env, policy, seed, record_trajectory=record_trajectory)
        return replace(episode, task_metrics={**episode.task_metrics, PAPER_RETURN: episode.team_return})
    if paper_env is None:
        return run_episode(env, policy, seed, record_trajectory=record_trajectory)
    actions: list[dict[str, Any]] = []
    episode = run_episode(env, _recording(policy, actions), seed, record_trajectory=record_trajectory)
    rescored = run_episode(paper_env, _replaying(actions), seed)
    same = (rescored.length, rescored.success, rescored.path_length)
    if same != (episode.length, episode.success, episode.path_length):
        raise RuntimeError(f"the paper-reward replay of episode seed {seed} is not the same episode: {same}")
    return replace(episode, task_metrics={**episode.task_metrics, PAPER_RETURN: rescored.team_return})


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
    env: ParallelEnv,
    policy: Policy,
    n_episodes: int,
    seed: int,
    n_trajectories: int = 0,
    paper_env: ParallelEnv | None = None,
) -> list[EpisodeResult]:
    """Run ``n_episodes`` greedy episodes with seeds ``seed, seed + 1, ...``.

    :param n_trajectories: record the robots' trajectories of the first that many episodes.
    :param paper_env: :func:`paper_reward_env` of a shaped-reward env, to rescore its episodes with the
        paper's reward (``None``: a shaped-reward env's episodes get no paper-term return).
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    return [_play(env, policy, seed + i, i < n_trajectories, paper_env) for i in range(n_episodes)]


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

    ``success_rate`` in [0, 1]; ``completion_time`` and ``path_length`` over successful episodes only
    (``nan`` if none), so that they measure how a success was reached, not how often; the failed
    episodes apart: their number ``failures`` and their mean path length ``path_length_failed``;
    ``team_return`` the training reward's return, ``paper_return`` the paper's (``nan`` if not scored).
    """
    successes = [e for e in episodes if e.success]
    failures = [e for e in episodes if not e.success]
    task_keys = sorted({key for e in episodes for key in e.task_metrics} - {PAPER_RETURN})
    summary = {
        "success_rate": float(np.mean([e.success for e in episodes])),
        "team_return": float(np.mean([e.team_return for e in episodes])),
        "paper_return": _nanmean([e.task_metrics.get(PAPER_RETURN, np.nan) for e in episodes]),
        "completion_time": _nanmean([e.completion_time for e in successes]),
        "path_length": _nanmean([e.path_length for e in successes]),
        "failures": float(len(failures)),
        "path_length_failed": _nanmean([e.path_length for e in failures]),
        "collisions": float(np.mean([e.collisions for e in episodes])),
        "episode_length": float(np.mean([e.length for e in episodes])),
        "n_episodes": float(len(episodes)),
    }
    summary.update(
        {f"task/{key}": _nanmean([e.task_metrics.get(key, np.nan) for e in episodes]) for key in task_keys}
    )
    return summary
