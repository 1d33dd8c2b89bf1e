"""The hint ladder (``role_hints``): the entity levels use no joint assignment, treat robots alike, stay
inside their spaces, and the hinted levels keep their layout."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs.core import roles
from sb3_ranch.envs.core.coverage import cover_cost
from sb3_ranch.envs.core.entity_obs import target_local_features
from sb3_ranch.envs.herding import env as herding_env
from sb3_ranch.envs.herding.drive import drive_local_features
from sb3_ranch.envs.heuristics import RandomPolicy
from sb3_ranch.envs.interception import env as interception_env
from sb3_ranch.envs.interception import roles as interception_roles
from sb3_ranch.envs.interception.roles import LEAD
from sb3_ranch.envs.patrol import env as patrol_env

LEVELS = ("local", "none")
DECISION_INTERVAL = {"patrol": 5, "interception": 5, "herding": 10}


def _env(task: str, role_hints: str, **kwargs):
    kwargs = {"reward_mode": "shaped", "decision_interval": DECISION_INTERVAL[task], **kwargs}
    return make_parallel_env(task, role_hints=role_hints, **kwargs)


def _play(env, seed: int, steps: int) -> list:
    policy, out = RandomPolicy(seed), []
    observations, _ = env.reset(seed=seed)
    for _ in range(steps):
        if not env.agents:
            break
        out.append(env.step(policy.act(env, observations)))
        observations = out[-1][0]
    return out


def _no_assignment(*args, **kwargs):
    raise AssertionError("a joint assignment was computed")


@pytest.fixture(name="assignment_disabled")
def fixture_assignment_disabled(monkeypatch):
    """Every piece of role-assignment code raises when called."""
    for cls in (
        patrol_env.PatrolEnv,
        herding_env.HerdingEnv,
        make_parallel_env("interception").unwrapped.__class__,
    ):
        monkeypatch.setattr(cls, "_role_targets", _no_assignment)
    monkeypatch.setattr(herding_env.HerdingEnv, "_drive_points", _no_assignment)
    monkeypatch.setattr(interception_roles.InterceptionRoles, "targets", _no_assignment)
    for module in (roles, patrol_env, herding_env, interception_roles):
        monkeypatch.setattr(module, "greedy_assignment", _no_assignment)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("reward_mode", ["shaped", "difference", "paper"])
def test_entity_levels_step_without_any_assignment(assignment_disabled, task, reward_mode):
    for level in LEVELS:
        steps = _play(_env(task, level, reward_mode=reward_mode, max_cycles=300), seed=3, steps=60)
        assert len(steps) >= 20
    with pytest.raises(
        AssertionError, match="joint assignment"
    ):  # the hinted levels do assign (the patch bites)
        _play(_env(task, "direction"), seed=3, steps=5)


def _swapped(env, seed: int) -> tuple[dict, dict]:
    """Reset ``env`` with ``seed``, swap robots 0 and 1, return (first observations, first-step results)."""
    env.reset(seed=seed)
    e = env.unwrapped
    e.set_positions(robot_pos=e.pasture.robot_pos[[1, 0, *range(2, e.n_robots)]].copy())
    return e._observations()


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("reward_mode", ["shaped", "difference"])
def test_swapping_two_robots_swaps_their_observations_and_rewards(task, level, reward_mode):
    plain, swapped = _env(task, level, reward_mode=reward_mode), _env(task, level, reward_mode=reward_mode)
    plain.reset(seed=11)
    plain.unwrapped.set_positions(robot_pos=plain.unwrapped.pasture.robot_pos.copy())
    first = plain.unwrapped._observations()
    first_swapped = _swapped(swapped, 11)
    order = ["robot_1", "robot_0", "robot_2"]
    for agent, other in zip(plain.possible_agents, order, strict=True):
        np.testing.assert_allclose(first_swapped[agent], first[other], atol=1e-6)
    actions = {"robot_0": 1, "robot_1": 3, "robot_2": 6}  # +x, +y, -y*: three different headings
    obs, rewards, *_ = plain.step(actions)
    swapped_actions = {
        agent: actions[other] for agent, other in zip(plain.possible_agents, order, strict=True)
    }
    obs_swapped, rewards_swapped, *_ = swapped.step(swapped_actions)
    for agent, other in zip(plain.possible_agents, order, strict=True):
        assert rewards_swapped[agent] == pytest.approx(rewards[other], rel=1e-9, abs=1e-9)
        np.testing.assert_allclose(obs_swapped[agent], obs[other], atol=1e-6)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("level", LEVELS)
def test_observations_and_state_stay_in_their_spaces(task, level):
    env = _env(task, level, max_cycles=400, obs_agent_id=True)
    observations, _ = env.reset(seed=5)
    policy = RandomPolicy(5)
    while env.agents:
        assert env.state_space.contains(env.state())
        assert all(env.observation_space(a).contains(o) for a, o in observations.items())
        observations, *_ = env.step(policy.act(env, observations))
    assert env.state().shape == env.state_space.shape


@pytest.mark.parametrize("task", TASKS)
def test_local_features_are_computed_from_the_robots_own_observation(task):
    """Each ``*_local`` block equals a function of the same observation's entity blocks."""
    env = _env(task, "local")
    layout, size = env.unwrapped.obs_layout, env.unwrapped.world.size
    for observations, *_ in _play(env, seed=2, steps=40)[::5]:
        obs = np.stack(list(observations.values())).astype(np.float64)
        mates = layout.view(obs, "teammates")
        if task == "herding":
            expected = drive_local_features(
                layout.view(obs, "herd")[:, 0], layout.view(obs, "pen")[:, 0], mates, size
            )
            np.testing.assert_allclose(layout.view(obs, "drive_local")[:, 0], expected, atol=1e-5)
            continue
        for name in ("waypoints", "predators") if task == "patrol" else ("runaways",):
            slots = layout.view(obs, name)
            rel = slots[..., :2] + (LEAD / size * slots[..., 2:4] if name == "runaways" else 0.0)
            expected = target_local_features(rel, slots[..., -1], mates[..., :2], mates[..., -1])
            np.testing.assert_allclose(layout.view(obs, f"{name}_local"), expected, atol=1e-5)


@pytest.mark.parametrize("task", TASKS)
def test_the_coordination_metric_is_an_episode_info_of_the_entity_levels(task):
    infos = _play(_env(task, "none", max_cycles=300), seed=4, steps=1000)[-1][4]
    assert 0.0 < infos["robot_0"]["distinct_targets"] <= 1.0
    assert (
        "distinct_targets"
        not in _play(_env(task, "direction", max_cycles=300), seed=4, steps=1000)[-1][4]["robot_0"]
    )


def test_role_hints_keep_the_hinted_layouts_and_reject_contradictions():
    alias = make_parallel_env("patrol", obs_role_target=True, obs_role_direction=True)
    level = make_parallel_env("patrol", role_hints="direction")
    assert alias.unwrapped.role_hints == "direction" == level.unwrapped.role_hints
    assert alias.observation_space("robot_0") == level.observation_space("robot_0")
    assert level.unwrapped.role_columns == slice(62, 67)
    assert make_parallel_env("patrol").unwrapped.role_columns is None
    with pytest.raises(ValueError, match="contradicts"):
        make_parallel_env("herding", role_hints="none", obs_role_target=True)
    with pytest.raises(ValueError, match="role_hints must be one of"):
        make_parallel_env("herding", role_hints="all")


@pytest.mark.parametrize(
    ("task", "dropped"),
    [
        ("patrol", 6 + 2),
        ("interception", 3),
        ("herding", 2),
    ],  # closer_teammates per target slot; herding + left
)
def test_local_teammate_features_false_drops_only_the_teammate_comparisons(task, dropped):
    full = make_parallel_env(task, role_hints="local", reward_mode="shaped")
    ablated = make_parallel_env(task, role_hints="local", reward_mode="shaped", local_teammate_features=False)
    agent = full.possible_agents[0]
    assert ablated.observation_space(agent).shape[0] == full.observation_space(agent).shape[0] - dropped
    obs_full, _ = full.reset(seed=5)
    obs_ablated, _ = ablated.reset(seed=5)
    for step in range(8):
        actions = {a: (step + i) % 9 for i, a in enumerate(full.agents)}
        obs_full, rewards_full, *_ = full.step(actions)
        obs_ablated, rewards_ablated, *_ = ablated.step(actions)
        assert rewards_full == rewards_ablated  # the observation is all that changes
    for block in ablated.obs_layout.blocks:
        kept = full.obs_layout.view(obs_full[agent][None], block.name)
        if block.name.endswith("_local"):
            assert "closer_teammates" not in block.features and "left_teammates" not in block.features
            names = full.obs_layout.block(block.name).features
            kept = kept[..., [names.index(f) for f in block.features]]
        np.testing.assert_array_equal(ablated.obs_layout.view(obs_ablated[agent][None], block.name), kept)


@pytest.mark.parametrize("level", ["direction", "target", "paper", "none"])
def test_local_teammate_features_false_needs_the_local_level(level):
    with pytest.raises(ValueError, match="local_teammate_features"):
        make_parallel_env("patrol", role_hints=level, local_teammate_features=False)
    with pytest.raises(ValueError, match="local_teammate_features"):
        make_parallel_env("patrol", role_hints="local", local_teammate_features="no")


def _cover_terms(e, robots) -> tuple[float, float]:
    """The team potential's cover part per robot scale and its herd part for the robot positions
    ``robots``, with the targets of the full team (so removing a robot removes only its cover)."""
    if e.metadata["name"].startswith("patrol"):
        points, is_open = e.coordination_targets()
        return patrol_env.COVER_SHAPING * (1.0 - cover_cost(robots, points, is_open, e.world.size)), 0.0
    if e.metadata["name"].startswith("interception"):
        points, loose = e.coordination_targets()
        r, w = e.n_runaways, e.guard_weight
        chase = r * cover_cost(robots, points, loose, interception_env.SHAPING_RANGE)
        ring = e._guard_ring()
        guard = cover_cost(robots, ring, np.ones(len(ring), bool), interception_env.SHAPING_RANGE)
        return interception_env.SHAPING_SCALE * (1.0 - (chase + w * guard) / (r + w)), 0.0
    line = e.drive_line()
    cost = cover_cost(robots, line, np.ones(len(line), bool), herding_env.ROLE_RANGE)
    return herding_env.ROLE_SHAPING * (1.0 - cost), e._herd_potential()


@pytest.mark.parametrize("task", TASKS)
def test_difference_potential_is_each_robots_marginal_share_of_the_team_potential(task):
    """``reward_mode="difference"``: robot i's potential = n_robots x (the cover part of the ``"shaped"``
    potential with the whole team minus the same without robot i), herding's herd part the team's."""
    env = _env(task, "none", reward_mode="difference", obs_agent_id=True)
    assert len(_play(env, seed=9, steps=8)) == 8
    e = env.unwrapped
    robots, n = e.pasture.robot_pos, e.n_robots
    full, herd = _cover_terms(e, robots)
    expected = [herd + n * (full - _cover_terms(e, np.delete(robots, i, axis=0))[0]) for i in range(n)]
    np.testing.assert_allclose(e._free_potential(), expected, atol=1e-9)
    assert np.ptp(expected) > 1e-3  # the robots' shares differ: a team value would fail


@pytest.mark.parametrize("level", LEVELS)
def test_guard_slots_list_the_potentials_ring_points_and_add_nothing_else(assignment_disabled, level):
    env = _env("interception", level, reward_mode="difference", guard_slots=True)
    plain = _env("interception", level, reward_mode="difference")
    layout, plain_layout = env.unwrapped.obs_layout, plain.unwrapped.obs_layout
    e, size, policy = env.unwrapped, env.unwrapped.world.size, RandomPolicy(6)
    observations, _ = env.reset(seed=6)
    plain_observations, _ = plain.reset(seed=6)
    for _ in range(5):
        obs = np.stack(list(observations.values())).astype(np.float64)
        plain_obs = np.stack(list(plain_observations.values())).astype(np.float64)
        for block in plain_layout.blocks:  # the default blocks are unchanged, value for value
            np.testing.assert_array_equal(
                layout.view(obs, block.name), plain_layout.view(plain_obs, block.name)
            )
        guard, ring = layout.view(obs, "guard"), e._guard_ring()
        assert (guard[..., -1] == 1.0).all()  # every ring point is always listed
        for i, robot in enumerate(e.pasture.robot_pos):
            by_distance = ring[np.argsort(np.hypot(*(ring - robot).T), kind="stable")]
            np.testing.assert_allclose(guard[i, :, :2] * size + robot, by_distance, atol=1e-4)
        if level == "local":
            mates = layout.view(obs, "teammates")
            expected = target_local_features(guard[..., :2], guard[..., -1], mates[..., :2], mates[..., -1])
            np.testing.assert_allclose(layout.view(obs, "guard_local"), expected, atol=1e-5)
        actions = policy.act(env, observations)
        for _ in range(6):  # a few decisions apart
            observations, *_ = env.step(actions)
            plain_observations, *_ = plain.step(actions)


def test_guard_slots_swap_with_the_robots():
    plain = _env("interception", "none", reward_mode="difference", guard_slots=True)
    swapped = _env("interception", "none", reward_mode="difference", guard_slots=True)
    plain.reset(seed=11)
    first = plain.unwrapped._observations()
    first_swapped = _swapped(swapped, 11)
    for agent, other in zip(plain.possible_agents, ["robot_1", "robot_0", "robot_2"], strict=True):
        np.testing.assert_allclose(first_swapped[agent], first[other], atol=1e-6)
