"""Interception, reward_mode='shaped': role targets, the potential and the event terms on hand-placed scenes
of the real env (no mocks), checked against values computed by hand from the module's constants."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.core.geometry import length
from sb3_ranch.envs.interception import env as it
from sb3_ranch.envs.interception import roles

GAMMA = 0.95


def _env(**kwargs):
    env = make_parallel_env(
        "interception", reward_mode="shaped", shaping_gamma=GAMMA, obs_role_target=True, **kwargs
    )
    env.reset(seed=7)
    return env


def _idle(env):
    return dict.fromkeys(env.agents, 0)


def _phi(d):
    return it.SHAPING_SCALE * (1.0 - min(d, it.SHAPING_RANGE) / it.SHAPING_RANGE)


def _loose_first_runaway(env):
    """Make runaway 0 break away on the next control step; the others much later."""
    env.break_time = np.array([0.0, 80.0, 90.0])
    env.step(_idle(env))
    assert env.loose.tolist() == [True, False, False]
    return env.runaway_animal[0]


def test_guard_targets_before_any_breakaway():
    """No runaway loose: evenly spaced points on the ROLE_GUARD_RADIUS ring, the first at angle pi/3
    (phase pi / 3 robots), each robot taking the nearest free one (greedy)."""
    env = _env()
    c = env.herd_centre.copy()
    r = roles.ROLE_GUARD_RADIUS
    ring = [c + r * np.array([np.cos(a), np.sin(a)]) for a in np.pi / 3 + 2 * np.pi / 3 * np.arange(3)]
    # robot 0 next to ring point 1 (angle pi), robot 1 next to point 2 (5 pi / 3), robot 2 next to point 0
    robots = np.array([ring[1] + [0.5, 0.0], ring[2] + [0.0, -0.5], ring[0] + [0.3, 0.3]])
    env.set_positions(robot_pos=robots)
    targets = env._role_targets()
    np.testing.assert_allclose(targets, [ring[1], ring[2], ring[0]], atol=1e-9)
    np.testing.assert_allclose(env._potential(), [_phi(0.5), _phi(0.5), _phi(0.3 * np.sqrt(2))])


def test_loose_runaway_goes_to_the_nearest_robot():
    """The loose runaway's interception point (LEAD m ahead on its escape line) goes to the nearest robot;
    the two free robots split the two guard points of the ring (phase pi / 2)."""
    env = _env()
    animal = _loose_first_runaway(env)
    pos = env.pasture.cattle_pos[animal].copy()
    point = pos + roles.LEAD * env.escape_dir[0]
    c = env.herd_centre.copy()
    r = roles.ROLE_GUARD_RADIUS
    up, down = c + [0.0, r], c - [0.0, r]  # ring points at angles pi/2 and 3 pi/2
    robots = np.array([down + [1.0, 0.0], point + [2.0, 0.0], up + [0.0, 1.0]])
    env.set_positions(robot_pos=robots)
    np.testing.assert_allclose(env._role_targets(), [down, point, up], atol=1e-9)
    np.testing.assert_allclose(env._potential(), [_phi(1.0), _phi(2.0), _phi(1.0)])
    obs = env._observations()
    role = obs["robot_1"][-3:]
    np.testing.assert_allclose(role, [-0.02, 0.0, 0.02], atol=1e-6)


def test_idle_robots_earn_nothing_positive_while_nothing_happens():
    """Robots parked on their guard points, no runaway loose yet: every decision pays (gamma - 1) Phi plus the
    slow drift of the herd centre, which is < 0; no event term fires."""
    env = _env(decision_interval=5)
    env.break_time = np.array([60.0, 70.0, 80.0])
    env.set_positions(robot_pos=env._role_targets().copy())
    for _ in range(10):
        _, rewards, *_, infos = env.step(_idle(env))
        for agent in env.possible_agents:
            terms = infos[agent]["reward_terms"]
            assert terms["turned"] == 0.0 and terms["success"] == 0.0 and terms["failure"] == 0.0
            assert terms["guard"] == 0.0  # already on the slot when it was assigned: nothing earned
            assert rewards[agent] < 0.0


def test_guard_event_pays_once_on_reaching_the_slot():
    """A free robot placed 4 m east of its ring slot walks west: GUARD_BONUS on the first step it is within
    GUARD_REACH of the slot, never again (until roles are reassigned)."""
    env = _env()
    env.break_time = np.array([60.0, 70.0, 80.0])
    robots = env._role_targets().copy()
    robots[0] += [4.0, 0.0]
    env.set_positions(robot_pos=robots)
    paid = []
    for _ in range(12):
        _, _, _, _, infos = env.step({"robot_0": 5, "robot_1": 0, "robot_2": 0})  # 5 = west
        d = np.linalg.norm(env._role_targets()[0] - env.pasture.robot_pos[0])
        paid.append((infos["robot_0"]["reward_terms"]["guard"], d))
        assert infos["robot_1"]["reward_terms"]["guard"] == 0.0
    first = next(k for k, (_, d) in enumerate(paid) if d <= roles.GUARD_REACH)
    assert [g for g, _ in paid] == [it.GUARD_BONUS * (k == first) for k in range(len(paid))]


def test_shaping_is_gamma_phi_next_minus_phi():
    env = _env(decision_interval=5)
    rng = np.random.default_rng(1)
    while env.agents:
        before = env._potential().copy()
        _, rewards, terminations, _, infos = env.step({a: int(rng.integers(9)) for a in env.agents})
        after = 0.0 if terminations["robot_0"] else env._potential()
        expected = GAMMA * after - before
        for i, agent in enumerate(env.possible_agents):
            terms = infos[agent]["reward_terms"]
            assert terms["shaping"] == pytest.approx(float(np.broadcast_to(expected, (3,))[i]))
            assert rewards[agent] == pytest.approx(sum(terms.values()))


def test_turn_back_pays_on_the_step_a_robot_stands_in_front():
    """A robot placed 4 m in front of the loose runaway (inside its flight zone, ahead of the shoulder)
    turns it back on the next step: that robot alone is paid TURN_BONUS * TURN_TIME / (seconds loose +
    TURN_TIME); the step before paid no event."""
    env = _env()
    animal = _loose_first_runaway(env)
    far = env.pasture.robot_pos.copy()
    far[:] = env.area_centre + np.array([[-40.0, -40.0], [-40.0, 40.0], [40.0, -40.0]])  # far off
    env.set_positions(robot_pos=far)
    _, _, _, _, infos = env.step(_idle(env))
    assert infos["robot_0"]["reward_terms"]["turned"] == 0.0
    front = env.pasture.cattle_pos[animal] + 4.0 * env.escape_dir[0]
    far[1] = front
    env.set_positions(robot_pos=far)
    _, _, _, _, infos = env.step(_idle(env))
    assert env.turned[0] and not env.loose[0]
    loose_for = env.time - 0.0  # seconds since the break-away at t = 0
    bonus = it.TURN_BONUS * it.TURN_TIME / (loose_for + it.TURN_TIME)
    for i, agent in enumerate(env.possible_agents):
        assert infos[agent]["reward_terms"]["turned"] == pytest.approx(bonus * (i == 1))


def test_escape_is_a_failure_with_zero_terminal_potential():
    env = _env()
    before = env._potential().copy()
    cattle = env.pasture.cattle_pos.copy()
    cattle[0] = env.area_centre + [env.area_radius + 5.0, 0.0]  # outside the designated area
    env.set_positions(cattle_pos=cattle)
    before = env._potential().copy()
    _, rewards, terminations, _, infos = env.step(_idle(env))
    assert all(terminations.values())
    for i, agent in enumerate(env.possible_agents):
        terms = infos[agent]["reward_terms"]
        assert terms["failure"] == -it.FAILURE_PENALTY
        assert terms["shaping"] == pytest.approx(-before[i])
        assert rewards[agent] == pytest.approx(-it.FAILURE_PENALTY - before[i])


def test_guard_arrivals_kernel_is_the_numpy_rule():
    """``guard_arrival_kernel`` gives what ``length(targets - robot_pos) <= GUARD_REACH`` and the masks gave,
    at the reach exactly too, and marks each arrival reached once."""
    rng = np.random.default_rng(0)
    for trial in range(3000):
        m = int(rng.integers(1, 6))
        targets = rng.normal(0.0, rng.choice([0.5, 2.0, 50.0]), (m, 2))
        robots = targets + rng.normal(0.0, rng.choice([0.3, 1.5, 3.0]), (m, 2))
        if trial % 3 == 0:  # exactly at the reach (a 3-4-5 triangle and an axis step)
            step = [0.6, 0.8] if trial % 2 else [1.0, 0.0]
            robots[0] = targets[0] + roles.GUARD_REACH * np.array(step)
        runaway, reached = rng.integers(-1, 2, m), rng.random(m) < 0.3
        expected = (length(targets - robots) <= roles.GUARD_REACH) & (runaway < 0) & ~reached
        arrived, marks = np.empty(m, dtype=bool), reached.copy()
        roles.guard_arrival_kernel(targets, robots, runaway, marks, arrived)
        assert np.array_equal(arrived, expected) and np.array_equal(marks, reached | expected)


@pytest.mark.parametrize("guard_weight", [0.0, 1.0, 3.0])
def test_entity_level_potential_weighs_the_guard_ring_by_guard_weight(guard_weight):
    """Before any break-away the chase cost is 0, so ``Phi = 2 * n * (1 - w * guard / (n_runaways + w))``."""
    env = make_parallel_env(
        "interception", role_hints="none", reward_mode="shaped", guard_weight=guard_weight, shaping_gamma=0.95
    )
    env.reset(seed=4)
    e = env.unwrapped
    assert not e.loose.any()
    ring = e._guard_ring()
    guard = np.mean(np.minimum(length(e.pasture.robot_pos[:, None] - ring[None]).min(axis=0), 60.0)) / 60.0
    expected = it.SHAPING_SCALE * 3 * (1.0 - guard_weight * guard / (e.n_runaways + guard_weight))
    np.testing.assert_allclose(e._free_potential(), np.full(3, expected))
    assert guard > 0.05  # the robots start side by side: the ring is not covered, so the weight shows
