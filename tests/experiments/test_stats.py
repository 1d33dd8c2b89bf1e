"""Statistics against cases computed by hand."""

import math

import numpy as np
import pytest
from scipy import stats as sps

from sb3_ranch.experiments import stats


def test_ranksum_exact_fully_separated_groups():
    # U = 0; exact two-sided p = 2 / C(6, 3) = 0.1, and 2 / C(10, 5) = 2 / 252 for 5 vs 5.
    result = stats.ranksum_test([1, 2, 3], [4, 5, 6])
    assert (result.statistic, result.method) == (0.0, "exact")
    assert result.pvalue == pytest.approx(0.1)
    assert stats.ranksum_test([6, 7, 8, 9, 10], [1, 2, 3, 4, 5]).pvalue == pytest.approx(2 / 252)


def test_exact_floor_with_ties_at_3_vs_3():
    """3 vs 3 runs at 100 % against 75 %: only the two splits that put the three 100 % runs in one group
    are as extreme as the observed one, p = 2 / C(6, 3) = 0.1; the tie-corrected normal approximation
    (U = 9, var = 9 / 12 * (7 - 48 / 30) = 4.05, z = 4 / sqrt(4.05)) gives 0.047."""
    result = stats.ranksum_test([1.0, 1.0, 1.0], [0.75, 0.75, 0.75])
    assert (result.statistic, result.method) == (9.0, "exact")
    assert result.pvalue == pytest.approx(0.1)
    normal = math.erfc(4.0 / math.sqrt(4.05) / math.sqrt(2.0))
    assert normal == pytest.approx(0.0468, abs=1e-4) and result.pvalue > 2 * normal


def test_exact_floor_at_2_vs_2_with_ties():
    # 2 vs 2, ties within groups: 2 of the C(4, 2) = 6 splits are as extreme: p = 1/3.
    assert stats.ranksum_test([1.0, 1.0], [0.0, 0.0]).pvalue == pytest.approx(1 / 3)


def test_exact_p_with_ties_at_5_vs_5_two_levels():
    """x = [1, 1, 1, 1, .9], y = [1, .9, .9, .9, .9]: five runs at each level; a split is fixed by k, the
    runs at 1.0 in the first group, and the rank sum grows with k. Splits per k: C(5, k) C(5, 5 - k) =
    1, 25, 100, 100, 25, 1 for k = 0..5 (252 in all); observed k = 4, |k - 2.5| >= 1.5 for k in
    {0, 1, 4, 5}: p = 52 / 252 = 0.206 (the tie-corrected normal approximation: 0.093)."""
    result = stats.ranksum_test([1, 1, 1, 1, 0.9], [1, 0.9, 0.9, 0.9, 0.9])
    # U: 4 x 4 wins of 1.0 over 0.9, 4 + 4 ties: 16 + 4 = 20
    assert (result.statistic, result.method) == (20.0, "exact")
    assert result.pvalue == pytest.approx(52 / 252)


def test_exact_p_with_ties_at_5_vs_5_three_levels():
    """x = [1, 1, 1, .9, .9], y = [1, .9, .8, .8, .8]. Pooled: 0.8 x3 (ranks 1-3, midrank 2), 0.9 x3
    (ranks 4-6, midrank 5), 1.0 x4 (ranks 7-10, midrank 8.5). A split is fixed by (a, b, c), the first
    group's runs at 0.8, 0.9, 1.0 (a + b + c = 5), with W = 2a + 5b + 8.5c and C(3, a) C(3, b) C(4, c)
    splits; E W = 5 * 11 / 2 = 27.5, observed (0, 2, 3): W = 35.5, |W - E W| = 8. All 252 splits:

    | (a, b, c) | W | splits | | (a, b, c) | W | splits |
    |---|---|---|---|---|---|---|
    | (1, 0, 4) | 36.0 | 3 * | | (0, 3, 2) | 32.0 | 6 |
    | (0, 1, 4) | 39.0 | 3 * | | (3, 1, 1) | 19.5 | 12 * |
    | (2, 0, 3) | 29.5 | 12 | | (2, 2, 1) | 22.5 | 36 |
    | (1, 1, 3) | 32.5 | 36 | | (1, 3, 1) | 25.5 | 12 |
    | (0, 2, 3) | 35.5 | 12 * | | (3, 2, 0) | 16.0 | 3 * |
    | (3, 0, 2) | 23.0 | 6 | | (2, 3, 0) | 19.0 | 3 * |
    | (2, 1, 2) | 26.0 | 54 | | | | |
    | (1, 2, 2) | 29.0 | 54 | | | | |

    (6 + 60 + 120 + 60 + 6 = 252). The starred rows have |W - 27.5| >= 8: 3 + 3 + 12 + 12 + 3 + 3 = 36,
    p = 36 / 252 = 1 / 7."""
    result = stats.ranksum_test([1, 1, 1, 0.9, 0.9], [1, 0.9, 0.8, 0.8, 0.8])
    assert result.statistic == pytest.approx(35.5 - 15)  # U = W - n (n + 1) / 2
    assert (result.method, result.pvalue) == ("exact", pytest.approx(1 / 7))


def test_exact_p_agrees_with_scipy_permutation_test():
    # an independent implementation: scipy's exact permutation test of the same rank-sum statistic
    x, y = [0.3, 0.5, 0.5, 0.9], [0.1, 0.5, 0.2, 0.2, 0.4]
    ranks = sps.rankdata(x + y)

    def deviation(a, b, axis):  # |W - E W| of the first group's rank sum
        return np.abs(a.sum(axis=axis) - len(x) * (len(x) + len(y) + 1) / 2)

    expected = sps.permutation_test(
        (ranks[: len(x)], ranks[len(x) :]), deviation, permutation_type="independent",
        alternative="greater", n_resamples=np.inf, vectorized=True,
    ).pvalue  # fmt: skip
    assert stats.ranksum_test(x, y).pvalue == pytest.approx(expected)


def test_monte_carlo_above_the_enumeration_limit(monkeypatch):
    # 12 vs 12 runs without ties: C(24, 12) = 2,704,156 splits > EXACT_SPLITS: seeded Monte Carlo, close to
    # scipy's exact Mann-Whitney distribution and never below 1 / (1 + resamples).
    x, y = np.arange(12) + 0.5, np.arange(12) + 4.0
    result = stats.ranksum_test(x, y, seed=1)
    exact = sps.mannwhitneyu(x, y, method="exact").pvalue
    assert result.method == "monte-carlo" and result.pvalue == pytest.approx(exact, abs=0.005)
    assert stats.ranksum_test(x, y, seed=1) == result
    separated = stats.ranksum_test(np.arange(12) + 100.0, np.arange(12), seed=1)
    assert separated.pvalue == pytest.approx(1 / (1 + stats.MONTE_CARLO_RESAMPLES))
    monkeypatch.setattr(stats, "EXACT_SPLITS", 10)  # the 252 splits of 5 vs 5 by Monte Carlo
    estimate = stats.ranksum_test([1, 1, 1, 0.9, 0.9], [1, 0.9, 0.8, 0.8, 0.8])
    assert estimate.method == "monte-carlo" and estimate.pvalue == pytest.approx(1 / 7, abs=0.005)


def test_stratified_test_by_hand():
    """Task A 2 vs 2: x = [1, 1], y = [0, 0]; 2 (W - E W) over the 6 splits: -4, 0, 4 with counts 1, 4, 1.
    Task B 3 vs 3: x = [1, 1, 1], y = [.75, .75, .75]; W - E W = -4.5, -1.5, 1.5, 4.5 with counts
    1, 9, 9, 1. Van Elteren weights 1 / (N_t + 1) = 1/5, 1/7: T = 2/5 + 4.5/7 = 1.043 observed; of the
    6 * 20 = 120 joint splits only (+2, +4.5) and (-2, -4.5) reach |T| >= 1.043 ((2, 1.5): 0.614,
    (0, 4.5): 0.643): p = 2 / 120 = 1/60, below both tasks' own floors (1/3 and 1/10)."""
    result = stats.stratified_ranksum_test([[1, 1], [1, 1, 1]], [[0, 0], [0.75, 0.75, 0.75]])
    assert (result.method, result.n_tasks) == ("exact", 2)
    assert result.statistic == pytest.approx(2 / 5 + 4.5 / 7)
    assert result.pvalue == pytest.approx(1 / 60)


def test_stratified_test_never_ranks_across_tasks():
    # x is better on task A and worse on task B: T = 0, p = 1. Pooled over tasks (task B's scores all
    # above task A's) the rank-sum test would mix the tasks' scales and find x ahead.
    x, y = [[4.0, 5.0, 6.0], [11.0, 12.0, 13.0]], [[1.0, 2.0, 3.0], [14.0, 15.0, 16.0]]
    result = stats.stratified_ranksum_test(x, y)
    assert (result.statistic, result.pvalue) == (0.0, 1.0)
    # the same direction on both tasks: 2 of the 20 * 20 joint splits, p = 2 / 400
    same = stats.stratified_ranksum_test([[4, 5, 6], [4, 5, 6]], [[1, 2, 3], [1, 2, 3]])
    assert same.pvalue == pytest.approx(2 / 400)
    # one task: the stratified test is the rank-sum test
    one = stats.stratified_ranksum_test([[1, 1, 1, 0.9, 0.9]], [[1, 0.9, 0.8, 0.8, 0.8]])
    assert one.pvalue == pytest.approx(1 / 7)
    empty = stats.stratified_ranksum_test([[1.0], [float("nan")]], [[], [2.0]])
    assert empty.method == "empty" and math.isnan(empty.pvalue)
    assert stats.stratified_ranksum_test([[1, 1], [2, 2]], [[1], [2]]).pvalue == 1.0
    with pytest.raises(ValueError, match="same number of tasks"):
        stats.stratified_ranksum_test([[1.0]], [[1.0], [2.0]])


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


def test_difference_bootstrap_interval_by_hand():
    # x = [0, 1]: a resample's IQM (the mean of two values) is 0, 0.5 or 1 with probability 1/4, 1/2, 1/4;
    # y = [0, 0] always gives 0. So the difference's 30th and 70th percentiles are both 0.5, and the 95 %
    # interval spans the support [0, 1].
    central = stats.difference_bootstrap_ci([0.0, 1.0], [0.0, 0.0], confidence=0.4, n_boot=20_000, seed=0)
    assert (central.estimate, central.low, central.high) == (0.5, 0.5, 0.5)
    wide = stats.difference_bootstrap_ci([0.0, 1.0], [0.0, 0.0], n_boot=20_000, seed=0)
    assert (wide.low, wide.high) == (0.0, 1.0)
    # groups that never overlap: every replicate difference is positive
    apart = stats.difference_bootstrap_ci([0.9, 0.95, 1.0], [0.1, 0.2, 0.3], n_boot=2000, seed=1)
    assert apart.low > 0 and apart.estimate == pytest.approx(0.75)
    assert math.isnan(stats.difference_bootstrap_ci([1.0], [float("nan")]).estimate)  # y has no finite score
    with pytest.raises(ValueError, match="n_boot"):
        stats.difference_bootstrap_ci([1.0], [0.0], n_boot=0)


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
