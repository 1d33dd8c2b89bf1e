"""The assignment-free cover cost and the coordination metric (envs/core/coverage.py), on hand-made scenes."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs.core.coverage import (
    CoordinationTally,
    cover_cost,
    distinct_share,
    heading_targets,
    marginal_cover,
)

ROBOTS = np.array([[0.0, 0.0], [10.0, 0.0], [50.0, 50.0]])
POINTS = np.array([[5.0, 0.0], [0.0, 3.0], [90.0, 90.0]])


def test_cover_cost_is_the_mean_nearest_robot_distance_over_all_points():
    is_open = np.array([True, True, False])
    # nearest robots: 5 m (robot 0 or 1) and 3 m (robot 0); the closed point counts as covered
    assert cover_cost(ROBOTS, POINTS, is_open, cap=10.0) == pytest.approx((0.5 + 0.3) / 3)
    assert cover_cost(ROBOTS, POINTS, np.ones(3, bool), cap=10.0) == pytest.approx((0.5 + 0.3 + 1.0) / 3)
    assert cover_cost(ROBOTS, POINTS, np.zeros(3, bool), cap=10.0) == 0.0


def test_cover_cost_ignores_which_robot_is_which():
    is_open = np.ones(3, bool)
    assert cover_cost(ROBOTS[::-1], POINTS, is_open, 60.0) == cover_cost(ROBOTS, POINTS, is_open, 60.0)


def test_marginal_cover_pays_the_single_nearest_robot_its_lead_over_the_second():
    is_open = np.array([True, True, False])
    # point 0: robots 0 and 1 tie at 5 m -> nobody's; point 1: robot 0 at 3 m, next robot 1 at hypot(10, 3)
    lead = (np.hypot(10.0, 3.0) - 3.0) / 20.0 / 3
    np.testing.assert_allclose(marginal_cover(ROBOTS, POINTS, is_open, cap=20.0), [lead, 0.0, 0.0])
    # capped at 10 m: robot 1 is beyond the cap from point 1, so robot 0 earns (10 - 3) / 10 / 3
    np.testing.assert_allclose(marginal_cover(ROBOTS, POINTS, is_open, cap=10.0), [0.7 / 3, 0.0, 0.0])
    # the closed far point earns nothing; opened, robot 2 is the only one within the cap (hypot(40, 40))
    far = (60.0 - np.hypot(40.0, 40.0)) / 60.0 / 3
    assert marginal_cover(ROBOTS, POINTS, np.array([False, False, True]), cap=60.0)[2] == pytest.approx(far)


def test_marginal_cover_is_the_cover_cost_without_the_robot_minus_with_it():
    rng = np.random.default_rng(0)
    for _ in range(50):
        robots, points = rng.uniform(0, 60, (4, 2)), rng.uniform(0, 60, (5, 2))
        is_open = rng.random(5) < 0.7
        full = cover_cost(robots, points, is_open, 30.0)
        without = [cover_cost(np.delete(robots, i, axis=0), points, is_open, 30.0) for i in range(4)]
        np.testing.assert_allclose(marginal_cover(robots, points, is_open, 30.0), np.subtract(without, full))
    lone = np.array([[0.0, 0.0]])  # one robot: without it every open point is uncovered
    assert marginal_cover(lone, POINTS[:1], np.ones(1, bool), 10.0)[0] == pytest.approx(0.5)


def test_heading_targets_follow_the_displacement():
    moves = np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, 0.0]])  # up toward point 1, left toward point 0, idle
    heading = heading_targets(ROBOTS, ROBOTS + moves, POINTS, np.ones(3, bool))
    np.testing.assert_array_equal(heading, [1, 0, -1])
    # a closed target is never headed for; sideways motion heads for nothing
    heading = heading_targets(ROBOTS, ROBOTS + moves, POINTS, np.array([True, False, True]))
    np.testing.assert_array_equal(heading, [-1, 0, -1])


def test_distinct_share_counts_duplicates_and_skips_trivial_decisions():
    assert distinct_share(np.array([0, 1, 2]), n_open=3) == 1.0
    assert distinct_share(np.array([0, 0, 1]), n_open=3) == pytest.approx(2 / 3)
    assert distinct_share(np.array([0, 0, 0]), n_open=2) == pytest.approx(1 / 2)
    assert distinct_share(np.array([0, 0, -1]), n_open=1) is None  # one target: nothing to split
    assert distinct_share(np.array([0, -1, -1]), n_open=3) is None  # one robot moving


def test_tally_averages_the_scored_decisions():
    tally = CoordinationTally()
    assert tally.metrics() == {}
    together = np.array([[-1.0, 0.0], [-1.0, 0.0], [0.0, 0.0]])  # both toward point 0
    tally.add(ROBOTS, ROBOTS + together, np.array([[-5.0, 0.0], [45.0, 40.0]]), np.ones(2, bool))
    tally.add(ROBOTS, ROBOTS + np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, 0.0]]), POINTS, np.ones(3, bool))
    assert tally.metrics() == {
        "distinct_targets": pytest.approx((0.5 + 1.0) / 2),
        "heading_to_targets": pytest.approx(4 / 6),  # two idle robot decisions
    }
