"""Constructor arguments, spaces, bad input errors, registry entries and pickling."""

import importlib
import pickle

import numpy as np
import pettingzoo
import pytest
from gymnasium import spaces

from sb3_ranch.envs import TASKS, herding_v0, interception_v0, make_parallel_env, patrol_v0
from sb3_ranch.envs.core.actions import ACTION_HEADINGS, decode_actions
from sb3_ranch.envs.core.config import HerdConfig, PatrolRewardConfig, PredatorConfig, WorldConfig

MODULES = {"patrol": patrol_v0, "interception": interception_v0, "herding": herding_v0}


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n_robots": 0}, "n_robots"),
        ({"n_robots": 11}, "n_robots"),
        ({"n_robots": 2.5}, "n_robots"),
        ({"n_cattle": 0}, "n_cattle"),
        ({"n_cattle": 500}, "n_cattle"),
        ({"max_cycles": 0}, "max_cycles"),
        ({"k_nearest": 0}, "k_nearest"),
        ({"continuous_actions": "yes"}, "continuous_actions"),
        ({"render_mode": "ascii"}, "render_mode"),
        ({"world": {"size": 10}}, "world"),
        ({"herd": 3}, "herd"),
        ({"reward_mode": "sparse"}, "reward_mode"),
        ({"common_reward": 1}, "common_reward"),
        ({"reward_mode": "difference"}, "'difference' needs role_hints"),  # at the default level "paper"
        ({"reward_mode": "difference", "role_hints": "direction"}, "'difference' needs role_hints"),
    ],
)
def test_bad_common_arguments_name_the_argument(task, kwargs, name):
    with pytest.raises(ValueError, match=name):
        make_parallel_env(task, **kwargs)


@pytest.mark.parametrize(
    ("task", "kwargs", "name"),
    [
        ("patrol", {"n_waypoints": 0}, "n_waypoints"),
        ("patrol", {"n_predators": 11}, "n_predators"),
        ("patrol", {"waypoint_radius": -1.0}, "waypoint_radius"),
        ("patrol", {"reward": {"coverage": 1}}, "reward"),
        ("interception", {"n_runaways": 0}, "n_runaways"),
        ("interception", {"n_cattle": 2, "n_runaways": 3}, "n_runaways"),
        ("interception", {"area_radius": 60.0}, "area_radius"),
        ("interception", {"breakaway_window": (10.0, 5.0)}, "breakaway_window"),
        (
            "interception",
            {"guard_weight": -1.0, "role_hints": "none", "reward_mode": "shaped"},
            "guard_weight",
        ),
        (
            "interception",
            {"guard_weight": 3.0, "role_hints": "direction", "reward_mode": "shaped"},
            "guard_weight",
        ),
        ("interception", {"guard_slots": True, "role_hints": "direction"}, "guard_slots"),
        ("interception", {"guard_slots": 1, "role_hints": "none"}, "guard_slots"),
        ("herding", {"pen_size": 1.0}, "pen_size"),
        ("herding", {"pen_fraction": 1.5}, "pen_fraction"),
        ("herding", {"pen_fraction": 0.0}, "pen_fraction"),
    ],
)
def test_bad_task_arguments_name_the_argument(task, kwargs, name):
    with pytest.raises(ValueError, match=name):
        make_parallel_env(task, **kwargs)


def test_error_message_gives_allowed_range():
    with pytest.raises(ValueError, match=r"n_robots must be an integer in \[1, 10\], got 12"):
        make_parallel_env("herding", n_robots=12)


def test_unknown_task_and_unexpected_argument():
    with pytest.raises(ValueError, match="task must be one of"):
        make_parallel_env("milking")
    with pytest.raises(TypeError):
        make_parallel_env("herding", n_waypoints=3)


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: WorldConfig(dt=0.0), "WorldConfig.dt"),
        (lambda: WorldConfig(robot_max_speed=-1.0), "WorldConfig.robot_max_speed"),
        (lambda: HerdConfig(flight_speed=0.5), "HerdConfig.flight_speed"),
        (lambda: HerdConfig(n_neighbours=0), "HerdConfig.n_neighbours"),
        (lambda: HerdConfig(graze_move_prob=1.5), "HerdConfig.graze_move_prob"),
        (lambda: PredatorConfig(spawn_window=(5.0, 1.0)), "spawn_window"),
        (lambda: PatrolRewardConfig(coverage=float("nan")), "PatrolRewardConfig.coverage"),
    ],
)
def test_config_validation(factory, field):
    with pytest.raises(ValueError, match=field):
        factory()


@pytest.mark.parametrize("task", TASKS)
def test_bad_actions_raise_clear_errors(task):
    env = make_parallel_env(task)
    env.reset(seed=0)
    for bad in (9, -1, 2.5, "left", np.array([1, 2]), np.int64(9), np.uint8(200), True, np.bool_(True)):
        with pytest.raises(ValueError, match=r"robot_0 must be an integer in \[0, 8\]"):
            env.step({"robot_0": bad})
    with pytest.raises(ValueError, match="unknown agent"):
        env.step({"robot_99": 0})
    cont = make_parallel_env(task, continuous_actions=True)
    cont.reset(seed=0)
    for bad in (np.array([1.5, 0.0]), np.array([0.1, 0.2, 0.3]), np.array([np.nan, 0.0]), 3):
        with pytest.raises(ValueError, match=r"robot_0 must be a finite array of shape \(2,\) in \[-1, 1\]"):
            cont.step({"robot_0": bad})
    # valid actions of either numpy or python type are accepted
    env.step({"robot_0": np.int64(3), "robot_1": 8})
    cont.step({"robot_0": np.array([1.0, -1.0], np.float32), "robot_1": [0.0, 0.5]})


def test_step_after_episode_end_needs_reset():
    env = make_parallel_env("herding", max_cycles=2)
    env.reset(seed=0)
    env.step(dict.fromkeys(env.agents, 0))
    env.step(dict.fromkeys(env.agents, 0))
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("n_robots", [1, 4, 10])
def test_spaces_shared_fixed_and_scaled_by_arguments(task, n_robots):
    env = make_parallel_env(task, n_robots=n_robots, n_cattle=7, k_nearest=3)
    obs, infos = env.reset(seed=1)
    assert env.agents == [f"robot_{i}" for i in range(n_robots)] == env.possible_agents
    first = env.observation_space("robot_0")
    expected = 5 + 4 * (n_robots - 1) + 5 + 4 * 3 + env.task_obs_dim
    assert first.shape == (expected,) and first.dtype == np.float32
    assert first.low.min() == -1.0 and first.high.max() == 1.0
    for agent in env.agents:
        assert env.observation_space(agent) is first  # one object, identical for parameter sharing
        assert env.action_space(agent) == spaces.Discrete(9)
        assert obs[agent].shape == (expected,)
    assert env.observation_space("robot_0") is first  # same object on every call
    cont = make_parallel_env(task, n_robots=n_robots, continuous_actions=True)
    assert cont.action_space("robot_0") == spaces.Box(-1.0, 1.0, (2,), np.float32)


def test_default_shapes_match_docstrings():
    shapes = {task: make_parallel_env(task).observation_space("robot_0").shape for task in TASKS}
    assert shapes == {"patrol": (62,), "interception": (56,), "herding": (43,)}
    for task, shape in shapes.items():
        doc = importlib.import_module(f"sb3_ranch.envs.{task}.env").__doc__
        assert f"| Observation Shape  | ({shape[0]},) with the defaults" in doc


@pytest.mark.parametrize("task", TASKS)
def test_versioned_modules_and_registry(task):
    module = MODULES[task]
    par = module.parallel_env(n_robots=2)
    assert isinstance(par, pettingzoo.ParallelEnv)
    aec = module.env(n_robots=2)
    assert isinstance(aec, pettingzoo.AECEnv)
    raw = module.raw_env(n_robots=2)
    assert isinstance(raw, pettingzoo.AECEnv)
    made = pettingzoo.make("parallel", f"sb3_ranch/{task}_v0", n_robots=2)
    assert type(made) is type(par) and made.n_robots == 2
    assert isinstance(pettingzoo.make("aec", f"sb3_ranch/{task}_v0"), pettingzoo.AECEnv)


@pytest.mark.parametrize("task", TASKS)
def test_ezpickle_round_trip_rebuilds_from_arguments(task):
    env = make_parallel_env(task, n_robots=2, n_cattle=9, max_cycles=77, continuous_actions=True)
    copy = pickle.loads(pickle.dumps(env))
    assert (copy.n_robots, copy.n_cattle, copy.max_cycles, copy.continuous_actions) == (2, 9, 77, True)
    a, _ = env.reset(seed=5)
    b, _ = copy.reset(seed=5)
    for agent in a:
        np.testing.assert_array_equal(a[agent], b[agent])


def test_a_scenario_must_implement_every_required_hook():
    from sb3_ranch.envs.core.base import RanchParallelEnv
    from sb3_ranch.envs.patrol import PatrolEnv

    required = {
        "_place_landmarks",
        "_initial_positions",
        "_reset_task",
        "_update_task",
        "_reward_terms",
        "_task_observation",
        "_task_metrics",
        "_task_load",
        "_task_state",
        "_entity_blocks",
        "_entity_observation",
        "coordination_targets",
    }
    assert RanchParallelEnv.__abstractmethods__ == required

    class NoRewards(PatrolEnv):
        _reward_terms = RanchParallelEnv._reward_terms

    with pytest.raises(TypeError, match="_reward_terms"):
        NoRewards()


def test_integer_action_types_give_the_same_command():
    """A Discrete action as a Python int, any numpy integer scalar or a 0-d array is the same command."""
    index = {"robot_0": 0, "robot_1": 1, "robot_2": 2}
    expected = decode_actions({"robot_0": 3, "robot_2": 8}, index, False)
    assert expected.tolist() == [ACTION_HEADINGS[3].tolist(), [0.0, 0.0], ACTION_HEADINGS[8].tolist()]
    for kind in (np.int64, np.int32, np.int8, np.uint8, np.uint64, np.array):
        command = decode_actions({"robot_0": kind(3), "robot_2": kind(8)}, index, False)
        assert command.dtype == np.float64 and np.array_equal(command, expected), kind


@pytest.mark.parametrize("task", TASKS)
def test_common_reward_gives_every_robot_the_team_sum_and_changes_nothing_else(task):
    kwargs = {"role_hints": "none", "reward_mode": "difference", "shaping_gamma": 0.95}
    own, common = make_parallel_env(task, **kwargs), make_parallel_env(task, common_reward=True, **kwargs)
    own.reset(seed=3)
    common.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        actions = {a: int(rng.integers(9)) for a in own.agents}
        obs, rewards, *_, infos = own.step(actions)
        obs_c, rewards_c, *_, infos_c = common.step(actions)
        team = sum(rewards.values())
        assert all(r == pytest.approx(team) for r in rewards_c.values())
        assert len(set(rewards.values())) > 1  # the robots' own rewards differ, so the check can fail
        for agent in own.agents:
            np.testing.assert_array_equal(obs[agent], obs_c[agent])
            assert infos[agent]["reward_terms"] == infos_c[agent]["reward_terms"]


def test_the_joint_env_refuses_common_reward():
    from sb3_ranch.envs.joint import make_joint_vec_env

    with pytest.raises(ValueError, match="common_reward"):
        make_joint_vec_env("interception", common_reward=True)
