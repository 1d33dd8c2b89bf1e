"""The parameter-sharing vector env factory: shapes, seeding, episode ends as SB3 sees them, episode stats."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import data_equivalence
from mpe2 import simple_spread_v4
from pettingzoo.utils import BaseParallelWrapper
from stable_baselines3 import DQN
from stable_baselines3.common.logger import configure

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs.heuristics import make_heuristic
from sb3_ranch.envs.vector import SharedPolicyVecEnv, TeamReturns, make_vec_env

SMALL = {"n_robots": 2, "n_cattle": 8}


def random_actions(vec_env, rng: np.random.Generator) -> np.ndarray:
    space = vec_env.action_space
    if isinstance(space, spaces.Discrete):
        return rng.integers(space.n, size=vec_env.num_envs)
    return rng.uniform(-1.0, 1.0, size=(vec_env.num_envs, *space.shape)).astype(np.float32)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize(("continuous", "n_robots"), [(False, 3), (True, 1)])
def test_shapes_follow_the_parallel_env(task, continuous, n_robots):
    vec_env = make_vec_env(task, n_envs=2, seed=0, continuous_actions=continuous, n_robots=n_robots)
    parallel_env = make_parallel_env(task, continuous_actions=continuous, n_robots=n_robots)
    agent = parallel_env.possible_agents[0]
    assert isinstance(vec_env.unwrapped, SharedPolicyVecEnv)
    assert vec_env.num_envs == 2 * n_robots
    assert vec_env.observation_space == parallel_env.observation_space(agent)
    assert vec_env.action_space == parallel_env.action_space(agent)
    if continuous:
        assert vec_env.action_space == spaces.Box(-1.0, 1.0, (2,), np.float32)
    else:
        assert isinstance(vec_env.action_space, spaces.Discrete)
    observations = vec_env.reset()
    assert observations.shape == (vec_env.num_envs, *vec_env.observation_space.shape)
    observations, rewards, dones, infos = vec_env.step(random_actions(vec_env, np.random.default_rng(0)))
    assert observations.shape == (vec_env.num_envs, *vec_env.observation_space.shape)
    assert rewards.shape == dones.shape == (vec_env.num_envs,)
    assert dones.dtype == bool
    assert len(infos) == vec_env.num_envs
    assert all(vec_env.observation_space.contains(obs) for obs in observations)


@pytest.mark.parametrize("task", TASKS)
def test_every_step_and_episode_end_matches_seeded_parallel_envs(task):
    """Copy ``c`` seeded ``seed + c`` replays a directly driven ParallelEnv: observations, rewards, ends,
    terminal observations, the env's episode-end infos (not overwritten by the automatic reset's infos),
    the TimeLimit.truncated rule and the automatic resets (which continue the copy's own generator)."""
    n_envs, seed, max_cycles = 2, 11, 6
    vec_env = make_vec_env(task, n_envs=n_envs, seed=seed, monitor=False, max_cycles=max_cycles, **SMALL)
    references = [make_parallel_env(task, max_cycles=max_cycles, **SMALL) for _ in range(n_envs)]
    reference_obs = [reference.reset(seed=seed + copy)[0] for copy, reference in enumerate(references)]
    agents = references[0].possible_agents
    observations, rng, n_time_limit_ends = vec_env.reset(), np.random.default_rng(0), 0
    for _ in range(2 * max_cycles + 2):
        np.testing.assert_array_equal(observations, [obs[agent] for obs in reference_obs for agent in agents])
        actions = random_actions(vec_env, rng)
        observations, rewards, dones, infos = vec_env.step(actions)
        for copy, reference in enumerate(references):
            rows = range(copy * len(agents), (copy + 1) * len(agents))
            obs, reward, terminated, truncated, info = reference.step(
                dict(zip(agents, actions[rows], strict=True))
            )
            np.testing.assert_array_equal(rewards[rows], np.float32([reward[agent] for agent in agents]))
            ended = all(terminated[agent] or truncated[agent] for agent in agents)
            assert dones[rows].tolist() == [ended] * len(agents)
            if ended:
                for row, agent in zip(rows, agents, strict=True):
                    np.testing.assert_array_equal(infos[row]["terminal_observation"], obs[agent])
                    assert infos[row]["TimeLimit.truncated"] == (truncated[agent] and not terminated[agent])
                    assert all(data_equivalence(infos[row][key], value) for key, value in info[agent].items())
                n_time_limit_ends += sum(infos[row]["TimeLimit.truncated"] for row in rows)
                obs, _ = reference.reset()
            reference_obs[copy] = obs
    assert n_time_limit_ends >= n_envs * len(agents)  # random robots run into the time limit


@pytest.mark.parametrize("task", TASKS)
def test_success_ends_are_terminal_with_team_return_and_success(task):
    """The heuristic drives one copy through the vector env until it succeeds: that end is a true terminal
    (no TimeLimit.truncated), and VecMonitor's episode stats carry the team return."""
    vec_env = make_vec_env(task, n_envs=1, seed=0)
    parallel_env = vec_env.unwrapped.parallel_envs[0]
    max_cycles = parallel_env.unwrapped.max_cycles
    heuristic = make_heuristic(task)
    observations = vec_env.reset()
    for _ in range(3 * max_cycles):
        actions = heuristic.act(
            parallel_env, dict(zip(parallel_env.possible_agents, observations, strict=True))
        )
        observations, _, dones, infos = vec_env.step(
            np.array([actions[agent] for agent in parallel_env.possible_agents])
        )
        if dones[0] and infos[0]["is_success"]:
            break
    else:
        pytest.fail(f"the {task} heuristic did not succeed in 3 episodes")
    episodes = [info["episode"] for info in infos]
    assert dones.all() and all(info["is_success"] for info in infos)
    assert not any(info["TimeLimit.truncated"] for info in infos)
    assert episodes[0]["l"] < max_cycles
    assert all(episode["is_success"] for episode in episodes)
    assert all(episode["team_return"] == episodes[0]["team_return"] for episode in episodes)
    assert episodes[0]["team_return"] == pytest.approx(
        sum(float(episode["r"]) for episode in episodes), rel=1e-5
    )


@pytest.mark.parametrize(("n_copies", "n_robots", "batch"), [(4, 3, 1), (4, 3, 7), (4, 3, 256), (2, 10, 5)])
def test_team_returns_equal_the_step_by_step_sums(n_copies, n_robots, batch):
    """Summing the kept rewards in batches gives the bits of adding each step's robot sum as it comes."""
    rng = np.random.default_rng(0)
    team_returns = TeamReturns(n_copies, n_robots, batch=batch)
    expected = np.zeros(n_copies)
    n_checked = 0
    for _ in range(2000):
        scale = 10.0 ** rng.uniform(-9, 9, n_copies * n_robots)  # wide: float64 sums round
        rewards = (rng.standard_normal(n_copies * n_robots) * scale).astype(np.float32)
        team_returns.add(rewards)
        expected += np.add.reduce(rewards.reshape(n_copies, n_robots), axis=1)
        if rng.random() < 0.05:  # some copies end their episode
            ended = rng.random(n_copies) < 0.5
            assert team_returns.end_episodes(ended).tobytes() == expected.tobytes()
            expected[ended] = 0.0
            n_checked += 1
    assert n_checked > 50
    team_returns.add(np.ones(n_copies * n_robots, dtype=np.float32))
    team_returns.clear()
    assert not team_returns.end_episodes(np.zeros(n_copies, dtype=bool)).any()


def test_team_returns_refuse_an_empty_batch():
    with pytest.raises(ValueError, match="batch"):
        TeamReturns(2, 3, batch=0)


@pytest.mark.parametrize("task", TASKS)
def test_team_return_is_the_sum_of_the_copys_rewards(task):
    """Random robots over several episodes of 3 copies: every episode's team return equals the float64 sum
    over its steps of the copy's robots' float32 rewards, added step by step."""
    vec_env = make_vec_env(task, n_envs=3, seed=0, max_cycles=40, **SMALL)
    n_robots = vec_env.unwrapped.n_robots
    rng = np.random.default_rng(1)
    running = np.zeros(3)
    vec_env.reset()
    n_episodes = 0
    for _ in range(150):
        _, rewards, dones, infos = vec_env.step(random_actions(vec_env, rng))
        running += np.add.reduce(rewards.reshape(3, n_robots), axis=1)
        for copy in np.flatnonzero(dones[::n_robots]):
            assert infos[copy * n_robots]["team_return"] == running[copy]
            running[copy] = 0.0
            n_episodes += 1
    assert n_episodes >= 9


@pytest.mark.parametrize("task", ["patrol", "interception"])
def test_failure_ends_are_terminal(task):
    """Idle robots (action 0) let a predator reach the herd / an animal escape before the time limit:
    a failure termination, which must not be flagged as a time-limit end either."""
    vec_env = make_vec_env(task, n_envs=1, seed=0)
    max_cycles = vec_env.unwrapped.parallel_envs[0].unwrapped.max_cycles
    vec_env.reset()
    for _ in range(max_cycles):
        _, _, dones, infos = vec_env.step(np.zeros(vec_env.num_envs, dtype=np.int64))
        if dones[0]:
            break
    assert dones.all() and infos[0]["episode"]["l"] < max_cycles
    assert not any(info["is_success"] or info["TimeLimit.truncated"] for info in infos)


@pytest.mark.parametrize("task", TASKS)
def test_sb3_stores_time_limit_ends_as_timeouts_and_logs_success(task, tmp_path):
    """Through SB3 itself: the replay buffer marks every time-limit end as a timeout (so DQN bootstraps
    there), episode stats with team return reach ``ep_info_buffer`` and ``rollout/success_rate`` is logged."""
    max_cycles = 5
    vec_env = make_vec_env(task, n_envs=2, max_cycles=max_cycles, **SMALL)
    model = DQN("MlpPolicy", vec_env, seed=0, learning_starts=10_000, buffer_size=1000)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(total_timesteps=vec_env.num_envs * 4 * max_cycles, log_interval=1)
    buffer = model.replay_buffer
    rows = slice(0, buffer.pos)
    assert buffer.dones[rows].sum() >= 4 * vec_env.num_envs
    np.testing.assert_array_equal(
        buffer.timeouts[rows], buffer.dones[rows]
    )  # random robots never succeed in 5 steps
    assert len(model.ep_success_buffer) >= 4 * vec_env.num_envs
    assert all("team_return" in episode for episode in model.ep_info_buffer)
    with open(tmp_path / "progress.csv") as progress:
        success_rates = [float(row["rollout/success_rate"]) for row in csv.DictReader(progress)]
    assert success_rates and all(0.0 <= rate <= 1.0 for rate in success_rates)


def test_seed_gives_each_copy_its_own_seed_for_the_next_reset():
    vec_env = make_vec_env("patrol", n_envs=2, **SMALL)
    assert vec_env.seed(5) == [5, 5, 6, 6]
    observations = vec_env.reset()
    for copy in range(2):
        expected, _ = make_parallel_env("patrol", **SMALL).reset(seed=5 + copy)
        np.testing.assert_array_equal(observations[2 * copy : 2 * copy + 2], list(expected.values()))
    np.testing.assert_array_equal(make_vec_env("patrol", n_envs=2, seed=5, **SMALL).reset(), observations)
    assert not np.array_equal(make_vec_env("patrol", n_envs=2, seed=7, **SMALL).reset(), observations)
    assert vec_env.unwrapped._seeds == [None] * 4  # SB3's contract: seeds are used by one reset only


def test_parallel_env_factory_and_vec_env_attributes():
    vec_env = make_vec_env(
        simple_spread_v4.parallel_env, n_envs=2, seed=0, N=3, max_cycles=4, render_mode="rgb_array"
    )
    assert vec_env.num_envs == 6
    assert vec_env.get_attr("max_cycles") == [4] * 6
    assert vec_env.get_attr("render_mode", indices=[0, 5]) == ["rgb_array"] * 2
    vec_env.reset()
    image = vec_env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    for _ in range(4):
        _, _, dones, infos = vec_env.step(np.zeros(6, dtype=np.int64))
    assert dones.all() and all(info["TimeLimit.truncated"] for info in infos)


def test_differing_reset_options_are_refused():
    vec_env = make_vec_env("patrol", n_envs=1, n_robots=2)
    vec_env.set_options([{"a": 1}, {"a": 2}])
    with pytest.raises(ValueError, match="options"):
        vec_env.reset()


class _FirstRobotEndsAlone(BaseParallelWrapper):
    """Ends the episode of the first robot only: an env that parameter sharing cannot serve."""

    def step(self, actions):
        observations, rewards, terminations, truncations, infos = super().step(actions)
        terminations[self.possible_agents[0]] = True
        return observations, rewards, terminations, truncations, infos


def _first_robot_ends_alone(continuous_actions: bool, **kwargs) -> BaseParallelWrapper:
    return _FirstRobotEndsAlone(make_parallel_env("patrol", continuous_actions=continuous_actions, **kwargs))


def test_episode_end_of_some_robots_only_is_refused():
    vec_env = make_vec_env(_first_robot_ends_alone, n_envs=1, **SMALL)
    vec_env.reset()
    with pytest.raises(RuntimeError, match="some robots only"):
        vec_env.step(np.zeros(2, dtype=np.int64))


@pytest.mark.parametrize(
    ("arguments", "name"),
    [
        ({"task": 3}, "task"),
        ({"task": "fetch"}, "task"),
        ({"task": lambda continuous_actions: "not an env"}, "task"),
        ({"n_envs": 0}, "n_envs"),
        ({"n_envs": 1.5}, "n_envs"),
        ({"n_envs": True}, "n_envs"),
        ({"seed": -1}, "seed"),
        ({"seed": "0"}, "seed"),
        ({"continuous_actions": 1}, "continuous_actions"),
        ({"monitor": None}, "monitor"),
        ({"n_robots": 0}, "n_robots"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(arguments, name):
    with pytest.raises(ValueError, match=name):
        make_vec_env(**{"task": "patrol", **arguments})
