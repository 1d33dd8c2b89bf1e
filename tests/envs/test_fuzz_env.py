"""Bad input fuzzed (hypothesis): constructor kwargs, actions, ``reset`` seeds and options. Every call
either works or raises one ``ValueError`` (``TypeError`` for a keyword the constructor does not have)
whose one-line message names the argument; over random action sequences the observations stay inside
their ``Box``, observations and rewards are finite and every episode ends within ``max_cycles``."""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.tasks import TASKS

#: the same examples on every run, so CI fails only for a change of the code; to explore new inputs run
#: ``SB3_RANCH_FUZZ_EXPLORE=1 python -m pytest ...`` (hypothesis then draws fresh examples each run)
FUZZ = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=not os.environ.get("SB3_RANCH_FUZZ_EXPLORE"),
)
SMALL = {"n_cattle": 6, "max_cycles": 20}  # small worlds: each example builds and steps an env

#: anything a user might pass by mistake, next to values that are fine
ODD_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**63), 2**63),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.integers(-3, 3), max_size=3),
    st.sampled_from([np.int64(3), np.float32(0.5), np.bool_(True), (1.0, 2.0), (5.0, 1.0), {"a": 1}]),
)
COMMON = [
    "n_robots",
    "n_cattle",
    "max_cycles",
    "continuous_actions",
    "render_mode",
    "k_nearest",
    "world",
    "herd",
    "predators",
    "decision_interval",
    "obs_agent_id",
    "obs_role_target",
    "obs_role_direction",
    "reward_mode",
    "shaping_gamma",
    "role_hints",
]
TASK_ARGS = {
    "patrol": ["n_waypoints", "n_predators", "waypoint_radius", "reward"],
    "interception": [
        "n_runaways",
        "area_radius",
        "breakaway_window",
        "reward",
        "guard_weight",
        "guard_slots",
    ],  # fmt: skip
    "herding": ["pen_size", "pen_fraction", "reward"],
}
#: the valid values a draw mixes in, so that contradictions between valid-looking values show up too
PLAUSIBLE = {
    "n_robots": st.integers(1, 4),
    "n_cattle": st.integers(1, 8),
    "max_cycles": st.integers(1, 30),
    "k_nearest": st.integers(1, 8),
    "decision_interval": st.integers(1, 6),
    "obs_agent_id": st.booleans(),
    "obs_role_target": st.booleans(),
    "obs_role_direction": st.booleans(),
    "continuous_actions": st.booleans(),
    "reward_mode": st.sampled_from(["paper", "shaped", "difference"]),
    "role_hints": st.sampled_from(["paper", "direction", "local", "none"]),
    "guard_weight": st.floats(0.0, 10.0),
    "guard_slots": st.booleans(),
    "shaping_gamma": st.floats(0.0, 1.0),
    "n_waypoints": st.integers(1, 5),
    "n_predators": st.integers(0, 3),
    "n_runaways": st.integers(1, 6),
    "breakaway_window": st.tuples(st.floats(0.0, 5.0), st.floats(0.0, 5.0)),
    "pen_fraction": st.floats(0.0, 1.0),
}


def _one_clear_error(error: Exception, names: list[str]) -> None:
    message = str(error)
    assert isinstance(error, ValueError | TypeError), f"{type(error).__name__}: {message}"
    assert message and "\n" not in message, repr(message)
    assert any(name in message for name in names), f"{message!r} names none of {names}"


@st.composite
def _kwargs(draw, task):
    names = draw(st.lists(st.sampled_from(COMMON + TASK_ARGS[task]), unique=True, max_size=4))
    kwargs = {}
    for name in names:
        plausible = PLAUSIBLE.get(name)
        kwargs[name] = draw(ODD_VALUES if plausible is None else st.one_of(plausible, ODD_VALUES))
    return {**SMALL, **kwargs}


def _check_episode_start(env) -> None:
    observations, _ = env.reset(seed=0)
    for agent, observation in observations.items():
        assert env.observation_space(agent).contains(observation)


@pytest.mark.parametrize("task", TASKS)
@FUZZ
@given(data=st.data())
def test_constructor_kwargs_work_or_fail_naming_the_argument(task, data):
    kwargs = data.draw(_kwargs(task))
    try:
        env = make_parallel_env(task, **kwargs)
    except Exception as error:  # noqa: BLE001  (what is raised is the point of the test)
        _one_clear_error(error, list(kwargs))
        return
    _check_episode_start(env)
    env.close()


def _action_values(continuous: bool):
    good = (
        st.lists(st.floats(-1.0, 1.0, width=32), min_size=2, max_size=2).map(np.float32)
        if continuous
        else st.integers(0, 8)
    )
    shapes = st.sampled_from([(), (1,), (2,), (3,), (2, 1)])
    arrays = shapes.flatmap(lambda shape: st.builds(np.full, st.just(shape), st.floats(-2, 2)))
    return st.one_of(good, ODD_VALUES, arrays, st.complex_numbers(max_magnitude=2))


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("continuous", [False, True])
@FUZZ
@given(data=st.data())
def test_actions_work_or_fail_naming_the_agent(task, continuous, data):
    env = make_parallel_env(task, continuous_actions=continuous, **SMALL)
    env.reset(seed=0)
    agent = data.draw(st.sampled_from(env.possible_agents))
    action = data.draw(_action_values(continuous))
    try:
        observations, rewards, *_ = env.step({agent: action})
    except Exception as error:  # noqa: BLE001
        _one_clear_error(error, [agent])
        # refused although the space contains it: only bools (not integers here), never a plain integer
        assert not env.action_space(agent).contains(action) or isinstance(action, bool | np.bool_ | list)
    else:
        assert all(math.isfinite(reward) for reward in rewards.values())
    env.close()


@pytest.mark.parametrize("task", TASKS)
@FUZZ
@given(
    seed=st.one_of(st.none(), st.integers(-5, 2**70), st.booleans(), st.floats(), st.text(max_size=3)),
    options=st.one_of(
        st.none(), st.just({}), st.dictionaries(st.text(max_size=3), st.integers()), ODD_VALUES
    ),
)
def test_reset_seed_and_options_work_or_fail_naming_them(task, seed, options):
    env = make_parallel_env(task, **SMALL)
    try:
        observations, infos = env.reset(seed=seed, options=options)
    except Exception as error:  # noqa: BLE001
        _one_clear_error(error, ["seed", "options"])
    else:
        assert set(observations) == set(infos) == set(env.agents)
    env.close()


@pytest.mark.parametrize("task", TASKS)
@FUZZ
@given(
    seed=st.integers(0, 2**32 - 1),
    max_cycles=st.integers(1, 25),
    decision_interval=st.integers(1, 4),
    continuous=st.booleans(),
    action_seed=st.integers(0, 2**32 - 1),
)
def test_random_play_stays_in_the_box_finite_and_ends_in_time(
    task, seed, max_cycles, decision_interval, continuous, action_seed
):
    env = make_parallel_env(
        task,
        n_cattle=8,
        max_cycles=max_cycles,
        decision_interval=decision_interval,
        continuous_actions=continuous,
        reward_mode="shaped" if seed % 2 else "paper",
    )
    observations, _ = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(int(rng.integers(2**31)))
    for _ in range(max_cycles):
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        observations, rewards, terminated, truncated, _ = env.step(actions)
        for agent, observation in observations.items():
            box = env.observation_space(agent)
            assert observation.dtype == box.dtype and np.all(np.isfinite(observation))
            assert box.contains(observation), (agent, observation.min(), observation.max())
        assert all(math.isfinite(reward) for reward in rewards.values())
        if all(terminated[a] or truncated[a] for a in terminated):
            break
    assert not env.agents  # the episode ended within max_cycles steps
    env.close()
