"""The shared episode loop: ``run_episode`` plays a game as the parameter-sharing vector env does."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs import make_parallel_env, make_vec_env
from sb3_ranch.envs.episodes import run_episode


def _heading_east(env, observations):
    return dict.fromkeys(observations, 1)


def test_unseeded_episodes_continue_the_game_like_the_vector_envs_automatic_reset():
    kwargs = {"n_robots": 2, "n_cattle": 6, "max_cycles": 15}
    env = make_parallel_env("interception", **kwargs)
    episodes = [run_episode(env, _heading_east, seed) for seed in (4, None, None)]
    env.close()
    vec_env = make_vec_env("interception", n_envs=1, seed=4, **kwargs)
    vec_env.reset()
    ends = []
    while len(ends) < 3:
        _, _, dones, infos = vec_env.step(np.ones(vec_env.num_envs, dtype=np.int64))
        if dones.any():
            ends.append(infos[0])
    vec_env.close()
    assert [e.length for e in episodes] == [info["episode"]["l"] for info in ends]
    assert [e.success for e in episodes] == [info["is_success"] for info in ends]
    # the vector env sums float32 rewards; run_episode sums the env's float64 ones
    team_returns = [info["team_return"] for info in ends]
    assert [e.team_return for e in episodes] == pytest.approx(team_returns, rel=1e-6)
    assert len({e.team_return for e in episodes}) == 3  # three different episodes, not one replayed


def test_seeded_episode_is_reproducible_and_records_the_trajectory():
    env = make_parallel_env("patrol", n_robots=2, max_cycles=10)
    first = run_episode(env, _heading_east, 9, record_trajectory=True)
    again = run_episode(env, _heading_east, 9)
    env.close()
    assert first.length == again.length == 10 and first.team_return == again.team_return
    assert first.trajectory.shape == (11, 2, 2) and first.herd.shape == (2, 20, 2)
