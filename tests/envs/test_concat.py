"""FlatConcatVecEnv returns exactly what SuperSuit's ConcatVecEnv of MarkovVectorEnv copies returns."""

from __future__ import annotations

import numpy as np
import pytest
import supersuit as ss
from gymnasium import spaces
from gymnasium.utils.env_checker import data_equivalence
from mpe2 import simple_spread_v4
from pettingzoo.utils.wrappers import BaseParallelWrapper

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.concat import FlatConcatVecEnv
from sb3_ranch.envs.fingerprint import TUNED


def supersuit_copies(factory, n_envs: int) -> ss.vector.ConcatVecEnv:
    return ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(factory()), n_envs, num_cpus=0)


def actions_of(space: spaces.Space, n: int, rng: np.random.Generator) -> np.ndarray:
    if isinstance(space, spaces.Discrete):
        return rng.integers(space.n, size=n)
    return rng.uniform(-1.0, 1.0, (n, *space.shape))  # float64: both must cast to the space's float32


FACTORIES = {
    "patrol-tuned": lambda: make_parallel_env("patrol", max_cycles=60, **TUNED["patrol"]),
    "interception-continuous": lambda: make_parallel_env(
        "interception", max_cycles=40, continuous_actions=True
    ),
    "herding": lambda: make_parallel_env("herding", max_cycles=30, n_robots=2, n_cattle=10),
    "mpe2-simple_spread": lambda: simple_spread_v4.parallel_env(N=3, max_cycles=25),
}


@pytest.mark.parametrize("name", list(FACTORIES))
def test_flat_concat_equals_supersuit(name):
    """Both paths stepped side by side over several episode ends (automatic resets) with the same actions:
    observations, rewards, termination and truncation flags (values and dtypes) and infos are equal, and
    ``ended_copies`` names the copies whose flags are set."""
    factory = FACTORIES[name]
    reference, flat = supersuit_copies(factory, 3), FlatConcatVecEnv(supersuit_copies(factory, 3))
    assert flat.num_envs == reference.num_envs and flat.observation_space == reference.observation_space
    assert data_equivalence(flat.reset(seed=7), reference.reset(seed=7))
    rng, n_ends = np.random.default_rng(0), 0
    for _ in range(130):
        actions = actions_of(flat.action_space, flat.num_envs, rng)
        got, expected = flat.step(actions), reference.step(actions.copy())
        for value, reference_value in zip(got[:4], expected[:4], strict=True):
            assert value.dtype == reference_value.dtype and value.shape == reference_value.shape
            np.testing.assert_array_equal(value, reference_value)
        assert data_equivalence(got[4], expected[4])
        flagged = np.logical_or(expected[2], expected[3]).reshape(3, -1).any(axis=1)
        assert flat.ended_copies == np.flatnonzero(flagged).tolist()
        n_ends += sum("terminal_observation" in info for info in got[4])
    assert n_ends >= 2 * flat.num_envs  # every copy went through automatic resets
    assert flat._ranch_arrays == (not name.startswith("mpe2"))  # ranch envs hand over arrays, others dicts


class DoubledRewards(BaseParallelWrapper):
    """A wrapper between the ranch env and the vector layer: its rewards must be the ones that arrive."""

    def step(self, actions):
        obs, rewards, terminations, truncations, infos = super().step(actions)
        return obs, {agent: 2 * r for agent, r in rewards.items()}, terminations, truncations, infos


def test_a_wrapped_ranch_env_goes_through_the_dicts():
    plain = FlatConcatVecEnv(supersuit_copies(lambda: make_parallel_env("patrol", max_cycles=20), 2))
    wrapped = FlatConcatVecEnv(
        supersuit_copies(lambda: DoubledRewards(make_parallel_env("patrol", max_cycles=20)), 2)
    )
    assert plain._ranch_arrays and not wrapped._ranch_arrays
    plain.reset(seed=3)
    wrapped.reset(seed=3)
    rng = np.random.default_rng(1)
    for _ in range(30):
        actions = rng.integers(9, size=plain.num_envs)
        got, doubled = plain.step(actions), wrapped.step(actions)
        np.testing.assert_array_equal(doubled[0], got[0])
        np.testing.assert_array_equal(doubled[1], 2 * got[1])


def test_refuses_black_death_copies():
    venv = ss.concat_vec_envs_v1(
        ss.vector.MarkovVectorEnv(make_parallel_env("patrol"), black_death=True), 1, num_cpus=0
    )
    with pytest.raises(ValueError, match="black_death"):
        FlatConcatVecEnv(venv)


@pytest.mark.parametrize("task", ["patrol", "interception", "herding"])
def test_ranch_envs_hand_over_what_their_dicts_hold(task):
    """``flat_observations`` / ``flat_step`` are the returned dicts' values in ``possible_agents`` order."""
    env = make_parallel_env(task, max_cycles=15)
    obs, _ = env.reset(seed=2)
    agents = env.possible_agents
    np.testing.assert_array_equal(env.flat_observations, np.stack([obs[a] for a in agents]))
    rng = np.random.default_rng(0)
    while env.agents:
        actions = dict(zip(agents, rng.integers(9, size=len(agents)).tolist(), strict=True))
        obs, rewards, terms, truncs, _ = env.step(actions)
        assert all(np.shares_memory(obs[a], env.flat_observations) for a in agents)
        np.testing.assert_array_equal(env.flat_observations, np.stack([obs[a] for a in agents]))
        step_rewards, terminated, truncated = env.flat_step
        assert step_rewards == [rewards[a] for a in agents]
        assert [terminated] * len(agents) == [terms[a] for a in agents]
        assert [truncated] * len(agents) == [truncs[a] for a in agents]
    assert truncated or terminated  # the loop ran to an episode end
