"""Multi-step determinism: PettingZoo 1.27's ``parallel_seed_test`` compares one step only."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo import ParallelEnv

from sb3_ranch.envs import TASKS, make_parallel_env

N_STEPS = 200


def rollout(env: ParallelEnv, seed: int, n_steps: int = N_STEPS) -> list[tuple]:
    """``n_steps`` of (observations, rewards, terminations, truncations, infos) from ``reset(seed=seed)``
    under actions from action spaces seeded independently of ``seed``; episode ends reset without a seed."""
    observations, infos = env.reset(seed=seed)
    for index, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(1000 + index)
    steps = [(observations, infos)]
    for _ in range(n_steps):
        step = env.step({agent: env.action_space(agent).sample() for agent in env.agents})
        steps.append(step)
        if any(step[2].values()) or any(step[3].values()):
            steps.append(env.reset())
    return steps


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("continuous", [False, True], ids=["discrete", "continuous"])
def test_same_seed_same_rollout_different_seed_different_rollout(task, continuous):
    """Episodes of 150 steps, so the 200-step rollouts also cover an episode end and the reset after it."""
    env = make_parallel_env(task, continuous_actions=continuous, max_cycles=150)
    reference = rollout(env, seed=3)
    fresh_env = make_parallel_env(task, continuous_actions=continuous, max_cycles=150)
    assert data_equivalence(rollout(fresh_env, seed=3), reference)
    assert data_equivalence(rollout(env, seed=3), reference)  # reseeding the used env replays it exactly
    other, agent = rollout(env, seed=4), env.possible_agents[0]
    assert not np.array_equal(other[0][0][agent], reference[0][0][agent])  # first observation
    assert not np.array_equal(other[-1][0][agent], reference[-1][0][agent])  # last observation
