"""Statistics against cases computed by hand."""

import math

import numpy as np
import pytest

from sb3_ranch.experiments import stats


def test_ranksum_exact_fully_separated_groups():
    # U = 0; exact two-sided p = 2 / C(6, 3) = 0.1, and 2 / C(10, 5) = 2 / 252 for 5 vs 5.
    result = stats.ranksum_test([1, 2, 3], [4, 5, 6])
    assert (result.statistic, result.method) == (0.0, "exact")
    assert result.pvalue == pytest.approx(0.1)
    assert stats.ranksum_test([6, 7, 8, 9, 10], [1, 2, 3, 4, 5]).pvalue == pytest.approx(2 / 252)


def test_ranksum_with_ties_uses_tie_corrected_normal_approximation():
    x, y = [1, 1, 2, 3], [2, 3, 3, 4]
    # Pairs x > y: (3 > 2) = 1; ties: (2, 2), (3, 3) x2 = 3 halves -> U = 2.5.
    u = 2.5
    n, m = 4, 4
    # Ranks of 1,1,2,2,3,3,3,4: tie groups of sizes 2, 2, 3 -> sum(t^3 - t) = 6 + 6 + 24 = 36.
    variance = n * m / 12 * ((n + m + 1) - 36 / ((n + m) * (n + m - 1)))
    z = (abs(u - n * m / 2) - 0.5) / math.sqrt(variance)  # continuity correction
    expected = math.erfc(z / math.sqrt(2))
    result = stats.ranksum_test(x, y)
    assert result.method == "asymptotic"
    assert result.statistic == pytest.approx(u)
    assert result.pvalue == pytest.approx(expected)


def test_ranksum_degenerate_and_empty():
    assert stats.ranksum_test([1.0, 1.0], [1.0, 1.0]).pvalue == 1.0
    assert math.isnan(stats.ranksum_test([], [1.0]).pvalue)
    # Non-finite values (a run without any success has no completion time) are dropped.
    assert stats.ranksum_test([1, 2, 3, float("nan")], [4, 5, 6]).pvalue == pytest.approx(0.1)


def test_iqm_is_mean_of_middle_half():
    assert stats.iqm([1, 2, 3, 4]) == pytest.approx(2.5)
    assert stats.iqm([0, 1, 2, 3, 4, 5, 6, 100]) == pytest.approx(3.5)
    assert stats.iqm(np.array([[0, 1, 2, 3], [4, 4, 4, 40]]), axis=1) == pytest.approx([1.5, 4.0])


def test_holm_step_down_by_hand():
    # Sorted 0.01, 0.03, 0.04 -> 3 * 0.01, 2 * 0.03, 1 * 0.04 -> monotone 0.03, 0.06, 0.06.
    assert stats.holm_adjust([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    # 2 * 0.5 = 1.0, then max(1.0, 1 * 0.9): the adjusted values never decrease along the order.
    assert stats.holm_adjust([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    adjusted = stats.holm_adjust([0.02, float("nan"), 0.01])  # nan does not count: m = 2
    assert adjusted[0] == pytest.approx(0.02) and adjusted[2] == pytest.approx(0.02)
    assert math.isnan(adjusted[1])
    with pytest.raises(ValueError, match="pvalues"):
        stats.holm_adjust([1.5])


def test_stratified_bootstrap_resamples_within_tasks():
    # Task A always 0, task B always 1: each stratified resample is {0, 0, 1, 1}, IQM 0.5 exactly.
    # An unstratified bootstrap of the pooled four values would vary.
    interval = stats.stratified_bootstrap_ci([[0.0, 0.0], [1.0, 1.0]], n_boot=500, seed=3)
    assert (interval.estimate, interval.low, interval.high) == (0.5, 0.5, 0.5)


def test_stratified_bootstrap_interval_properties():
    rng = np.random.default_rng(0)
    few = [rng.normal(size=5)]
    many = [rng.normal(size=500)]
    ci_few = stats.stratified_bootstrap_ci(few, seed=1)
    ci_many = stats.stratified_bootstrap_ci(many, seed=1)
    assert ci_few.low <= ci_few.estimate <= ci_few.high
    assert ci_many.high - ci_many.low < ci_few.high - ci_few.low
    assert stats.stratified_bootstrap_ci(few, seed=1) == ci_few  # seeded
    mean_ci = stats.stratified_bootstrap_ci([[1.0, 2.0, 3.0]], statistic=np.mean, seed=0)
    assert mean_ci.estimate == pytest.approx(2.0) and 1.0 <= mean_ci.low <= mean_ci.high <= 3.0
    with pytest.raises(ValueError, match="confidence"):
        stats.stratified_bootstrap_ci(few, confidence=1.5)
    with pytest.raises(ValueError, match="n_boot"):
        stats.stratified_bootstrap_ci(few, n_boot=0)


def test_probability_of_improvement_by_hand():
    # Pairs (2,1) win, (2,2) tie, (3,1) win, (3,2) win: (3 + 0.5) / 4.
    poi = stats.probability_of_improvement([[2.0, 3.0]], [[1.0, 2.0]], seed=0)
    assert poi.estimate == pytest.approx(0.875)
    assert 0.0 <= poi.low <= poi.high <= 1.0
    # Averaged over tasks: task 1 always better (1.0), task 2 always worse (0.0).
    two_tasks = stats.probability_of_improvement([[5.0, 6.0], [0.0]], [[1.0], [1.0, 2.0]], seed=0)
    assert (two_tasks.estimate, two_tasks.low, two_tasks.high) == (0.5, 0.5, 0.5)
    # Equals U / (n m) of the rank-sum test.
    x, y = [0.3, 0.9, 0.5, 0.7], [0.1, 0.6, 0.8]
    u = stats.ranksum_test(x, y).statistic
    assert stats.probability_of_improvement([x], [y]).estimate == pytest.approx(u / 12)
    with pytest.raises(ValueError, match="same number of tasks"):
        stats.probability_of_improvement([[1.0]], [[1.0], [2.0]])
