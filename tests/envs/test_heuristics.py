"""The scripted heuristics solve every task; uniformly random actions do not.

The full figures (100 seeded episodes per task, ``benchmarks/heuristic_success.py``) are >= 90 % for the
heuristics and <= 20 % for random actions (docs/environments.md). CI runs fewer episodes on other seeds
with thresholds that a policy at those rates passes: heuristic >= 13/16, random <= 2/10.
"""

import numpy as np
import pytest

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs.heuristics import RandomPolicy, commands_to_actions, make_heuristic, run_episodes


@pytest.mark.parametrize("task", TASKS)
def test_heuristic_solves_task(task):
    result = run_episodes(task, make_heuristic(task), n_episodes=16, seed=0)
    assert result["is_success"].sum() >= 13, result["is_success"]
    success = result["is_success"].astype(bool)
    assert np.all(result["completion_time"][success] < 100.0)  # decided before the time limit


@pytest.mark.parametrize("task", TASKS)
def test_random_actions_rarely_succeed(task):
    result = run_episodes(task, RandomPolicy(seed=0), n_episodes=10, seed=0)
    assert result["is_success"].sum() <= 2, result["is_success"]


@pytest.mark.parametrize("task", TASKS)
def test_heuristic_with_continuous_actions(task):
    result = run_episodes(task, make_heuristic(task), n_episodes=5, seed=50, continuous_actions=True)
    assert result["is_success"].sum() >= 4, result["is_success"]


def test_heuristic_actions_are_valid_for_both_modes():
    for continuous in (False, True):
        env = make_parallel_env("interception", continuous_actions=continuous)
        obs, _ = env.reset(seed=0)
        actions = make_heuristic("interception").act(env, obs)
        assert set(actions) == set(env.agents)
        for agent, action in actions.items():
            assert env.action_space(agent).contains(action)


def test_command_mapping_to_discrete_headings():
    env = make_parallel_env("herding", n_robots=3)
    env.reset(seed=0)
    commands = np.array([[1.0, 0.0], [0.0, -1.0], [0.05, 0.05]])
    assert commands_to_actions(env, commands) == {"robot_0": 1, "robot_1": 7, "robot_2": 0}


def test_make_heuristic_rejects_unknown_task():
    with pytest.raises(ValueError, match="task must be one of"):
        make_heuristic("milking")
