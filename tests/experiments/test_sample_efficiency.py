"""Sample efficiency: timesteps until the learning curve first reaches a success rate."""

from __future__ import annotations

import math

from sb3_ranch.experiments.evaluation import timesteps_to_success


def _curve(*rates):
    return [{"timesteps": 1000.0 * i, "success_rate": r} for i, r in enumerate(rates)]


def test_first_point_at_or_above_the_threshold():
    assert timesteps_to_success(_curve(0.0, 0.5, 0.8, 0.6, 0.9), 0.8) == 2000.0
    assert timesteps_to_success(_curve(0.0, 0.85), 0.8) == 1000.0


def test_never_reached_or_no_curve_is_nan():
    assert math.isnan(timesteps_to_success(_curve(0.1, 0.79), 0.8))
    assert math.isnan(timesteps_to_success([], 0.8))
