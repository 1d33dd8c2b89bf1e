"""Statistics for the comparison: exact permutation rank-sum tests (per task and stratified over tasks),
IQM with stratified bootstrap CIs, Holm, P(improvement).

The unit of replication is one training run (one seed): every function takes, per task, one score per
run (e.g. a run's success rate over its greedy evaluation episodes).

- **Wilcoxon rank-sum test** (the paper's test) per task, two-sided, with its p value from the *exact
  permutation distribution* of the rank sum: the pooled runs get midranks (ties share the mean of their
  ranks), every one of the C(n + m, n) ways to split them into groups of n and m is equally likely under
  the null hypothesis, and p is the share of splits whose rank sum lies at least as far from its mean
  n (n + m + 1) / 2 as the observed one. Ties are handled exactly, so p never falls below the floor of the
  design (2 / C(2n, n) for n vs n runs: 0.333 at 2 vs 2, 0.1 at 3 vs 3, 0.0079 at 5 vs 5); the normal
  approximation undercuts it (3 vs 3 runs at 75 % against 100 %: 0.047 against the exact 0.1). Splits are
  enumerated up to :data:`EXACT_SPLITS` (C(20, 10) = 184,756); above that p is a Monte Carlo estimate,
  (1 + hits) / (1 + :data:`MONTE_CARLO_RESAMPLES`), from a seeded generator (``method="monte-carlo"``).
- **Stratified rank-sum test** over tasks (van Elteren 1960): ranks are taken within each task, the
  statistic is the sum over tasks of (W_t - E W_t) / (N_t + 1) (W_t the rank sum of the first group in
  task t, N_t its runs), and its permutation distribution permutes the labels *within* each task only: the
  exact distribution is the convolution of the tasks' exact distributions. Runs of different tasks are
  never ranked against each other.
- **IQM** (interquartile mean, Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice"):
  the mean of the middle 50 % of the pooled scores, ``scipy.stats.trim_mean(x, 0.25)`` as in rliable.
- **Stratified bootstrap**: runs are resampled with replacement *within each task* (the strata), the
  statistic is computed on the pooled resample; 95 % percentile intervals, as rliable's default. Seeded.
- **Holm-Bonferroni** step-down correction over a family of p-values.
- **Probability of improvement** P(X > Y) + P(X = Y) / 2 per task (= U / (n m)), averaged over tasks,
  with a stratified bootstrap CI (both groups resampled independently within each task).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

DEFAULT_BOOTSTRAP_SAMPLES = 2000
DEFAULT_CONFIDENCE = 0.95
#: splits of one task enumerated exactly; a task with more is tested by Monte Carlo
EXACT_SPLITS = 200_000
#: random splits of the Monte Carlo p value (each task's labels permuted independently)
MONTE_CARLO_RESAMPLES = 100_000


@dataclass(frozen=True)
class RankSumResult:
    """Two-sided Wilcoxon rank-sum test of ``x`` against ``y``, p from the permutation distribution.

    :param statistic: U statistic of ``x`` (number of pairs with x > y, ties counting one half).
    :param pvalue: two-sided p-value (``nan`` when a group is empty).
    :param method: ``"exact"`` (every split enumerated), ``"monte-carlo"``, ``"degenerate"`` (all values
        equal: p = 1) or ``"empty"``.
    """

    statistic: float
    pvalue: float
    method: str


@dataclass(frozen=True)
class StratifiedTestResult:
    """Two-sided stratified (van Elteren) rank-sum test of ``x`` against ``y`` over tasks.

    :param statistic: sum over tasks of (W_t - E W_t) / (N_t + 1); > 0 when ``x`` ranks higher.
    :param pvalue: two-sided p-value from the within-task permutation distribution.
    :param method: as :attr:`RankSumResult.method`.
    :param n_tasks: tasks with at least one run in each group.
    """

    statistic: float
    pvalue: float
    method: str
    n_tasks: int


@dataclass(frozen=True)
class Interval:
    """A point estimate with a confidence interval ``[low, high]``."""

    estimate: float
    low: float
    high: float


def _finite(values: Sequence[float] | np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=float).ravel()
    return array[np.isfinite(array)]


@dataclass(frozen=True)
class _Stratum:
    """One task of a rank-sum test: its runs' doubled midranks (integers) and the first group's size.

    Doubling makes every midrank (a multiple of 1/2) an integer, so sums and their comparisons are exact.
    """

    doubled_ranks: np.ndarray
    n_first: int

    @classmethod
    def of(cls, x: np.ndarray, y: np.ndarray) -> _Stratum:
        ranks = sps.rankdata(np.concatenate([x, y]), method="average")
        return cls(np.rint(2.0 * ranks).astype(np.int64), x.size)

    @property
    def size(self) -> int:
        return self.doubled_ranks.size

    @property
    def n_splits(self) -> int:
        return math.comb(self.size, self.n_first)

    def centred(self, doubled_sums: np.ndarray) -> np.ndarray:
        """2 (W - E W) for doubled rank sums 2 W, with E W = n (N + 1) / 2."""
        return doubled_sums - self.n_first * (self.size + 1)

    def observed(self) -> int:
        return int(self.centred(self.doubled_ranks[: self.n_first].sum()))

    def exact_distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """The distinct values of 2 (W - E W) over all C(N, n) splits and how many splits give each."""
        splits = np.array(list(itertools.combinations(range(self.size), self.n_first)), dtype=np.int64)
        values, counts = np.unique(self.centred(self.doubled_ranks[splits].sum(axis=1)), return_counts=True)
        return values, counts.astype(float)

    def random_sums(self, n_resamples: int, rng: np.random.Generator) -> np.ndarray:
        """2 (W - E W) of ``n_resamples`` random splits."""
        shuffled = rng.permuted(np.tile(self.doubled_ranks, (n_resamples, 1)), axis=1)
        return self.centred(shuffled[:, : self.n_first].sum(axis=1))


def _convolve(
    first: tuple[np.ndarray, np.ndarray], second: tuple[np.ndarray, np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """The distribution of the sum of two independent integer statistics given as (values, counts)."""
    sums = np.add.outer(first[0], second[0]).ravel()
    weights = np.multiply.outer(first[1], second[1]).ravel()
    values, inverse = np.unique(sums, return_inverse=True)
    return values, np.bincount(inverse.ravel(), weights=weights)


def _permutation_pvalue(strata: Sequence[_Stratum], seed: int) -> tuple[float, str]:
    """Two-sided p of the van Elteren statistic sum_t (W_t - E W_t) / (N_t + 1) (one stratum: the
    rank-sum test), with labels permuted within each stratum: exact, or Monte Carlo for large strata.

    Each stratum's 2 (W_t - E W_t) is scaled by ``lcm / (N_t + 1)``, an integer, so the statistic is an
    integer multiple of ``1 / (2 lcm)`` and "as extreme" is an exact integer comparison."""
    common = math.lcm(*(s.size + 1 for s in strata))
    scales = [common // (s.size + 1) for s in strata]
    observed = abs(sum(scale * s.observed() for scale, s in zip(scales, strata, strict=True)))
    if all(s.n_splits <= EXACT_SPLITS for s in strata):
        values, counts = np.zeros(1, dtype=np.int64), np.ones(1)
        for scale, stratum in zip(scales, strata, strict=True):
            task_values, task_counts = stratum.exact_distribution()
            values, counts = _convolve((values, counts), (scale * task_values, task_counts))
        return float(counts[np.abs(values) >= observed].sum() / counts.sum()), "exact"
    rng = np.random.default_rng(seed)
    total = sum(
        scale * s.random_sums(MONTE_CARLO_RESAMPLES, rng) for scale, s in zip(scales, strata, strict=True)
    )
    hits = int(np.count_nonzero(np.abs(total) >= observed))
    return (1.0 + hits) / (1.0 + MONTE_CARLO_RESAMPLES), "monte-carlo"


def ranksum_test(x: Sequence[float], y: Sequence[float], seed: int = 0) -> RankSumResult:
    """Two-sided Wilcoxon rank-sum test with the p value of the exact permutation distribution (midranks
    for ties); Monte Carlo with :data:`MONTE_CARLO_RESAMPLES` seeded splits above :data:`EXACT_SPLITS`.

    Non-finite values (e.g. the completion time of a run without a single success) are dropped.

    :param x: scores of the first group (one per run).
    :param y: scores of the second group.
    :param seed: seed of the Monte Carlo generator (unused when the test is exact).
    :return: the U statistic of ``x``, the p-value and the method.
    """
    x_arr, y_arr = _finite(x), _finite(y)
    if x_arr.size == 0 or y_arr.size == 0:
        return RankSumResult(float("nan"), float("nan"), "empty")
    stratum = _Stratum.of(x_arr, y_arr)
    u = stratum.doubled_ranks[: x_arr.size].sum() / 2.0 - x_arr.size * (x_arr.size + 1) / 2.0
    if np.ptp(stratum.doubled_ranks) == 0:  # every value equal: no evidence of a difference
        return RankSumResult(float(u), 1.0, "degenerate")
    pvalue, method = _permutation_pvalue([stratum], seed)
    return RankSumResult(float(u), pvalue, method)


def stratified_ranksum_test(
    x_per_task: Sequence[Sequence[float]], y_per_task: Sequence[Sequence[float]], seed: int = 0
) -> StratifiedTestResult:
    """Two-sided van Elteren test: rank-sum statistics of the tasks, each weighted by 1 / (N_t + 1), summed;
    labels permuted within tasks (exact unless a task has more than :data:`EXACT_SPLITS` splits).

    Tasks where a group has no finite score are left out.

    :param x_per_task: per task, per-run scores of the first group.
    :param y_per_task: per task, per-run scores of the second group (same task order).
    :param seed: seed of the Monte Carlo generator (unused when the test is exact).
    """
    if len(x_per_task) != len(y_per_task):
        raise ValueError(
            f"x_per_task and y_per_task need the same number of tasks: {len(x_per_task)} != {len(y_per_task)}"
        )
    pairs = [(_finite(x), _finite(y)) for x, y in zip(x_per_task, y_per_task, strict=True)]
    strata = [_Stratum.of(x, y) for x, y in pairs if x.size and y.size]
    if not strata:
        return StratifiedTestResult(float("nan"), float("nan"), "empty", 0)
    statistic = sum(s.observed() / (2.0 * (s.size + 1)) for s in strata)
    if all(np.ptp(s.doubled_ranks) == 0 for s in strata):
        return StratifiedTestResult(statistic, 1.0, "degenerate", len(strata))
    pvalue, method = _permutation_pvalue(strata, seed)
    return StratifiedTestResult(statistic, pvalue, method, len(strata))


def iqm(values: Sequence[float] | np.ndarray, axis: int | None = None) -> float | np.ndarray:
    """Interquartile mean: the mean of the middle 50 % (``trim_mean(values, 0.25)``), rliable's IQM.

    :param values: scores; with ``axis=None`` all of them are pooled.
    :param axis: axis along which to compute (used by the vectorised bootstrap).
    """
    return sps.trim_mean(np.asarray(values, dtype=float), 0.25, axis=axis)


def holm_adjust(pvalues: Sequence[float]) -> np.ndarray:
    """Holm-Bonferroni step-down adjusted p-values, in the input order; ``nan`` entries stay ``nan``
    and do not count in the family size.

    Sorted ascending, p_(i) becomes max_{j <= i} min(1, (m - j + 1) p_(j)).
    """
    p = np.asarray(pvalues, dtype=float)
    adjusted = np.full(p.shape, np.nan)
    valid = np.flatnonzero(np.isfinite(p))
    if valid.size == 0:
        return adjusted
    if np.any((p[valid] < 0) | (p[valid] > 1)):
        raise ValueError(f"pvalues must lie in [0, 1], got {p[valid].tolist()}")
    order = valid[np.argsort(p[valid], kind="stable")]
    multipliers = valid.size - np.arange(valid.size)
    adjusted[order] = np.minimum(1.0, np.maximum.accumulate(multipliers * p[order]))
    return adjusted


def _check_bootstrap_args(n_boot: int, confidence: float) -> None:
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")


def _percentile_interval(estimate: float, replicates: np.ndarray, confidence: float) -> Interval:
    replicates = replicates[np.isfinite(replicates)]
    if replicates.size == 0:
        return Interval(estimate, float("nan"), float("nan"))
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(replicates, [tail, 100.0 - tail])
    return Interval(float(estimate), float(low), float(high))


def _resample(stratum: np.ndarray, n_boot: int, rng: np.random.Generator) -> np.ndarray:
    """(n_boot, n) resamples with replacement of one stratum, in one vectorised draw."""
    return stratum[rng.integers(0, stratum.size, size=(n_boot, stratum.size))]


def stratified_bootstrap_ci(
    scores_per_task: Sequence[Sequence[float]],
    statistic: Callable[..., np.ndarray] = iqm,
    n_boot: int = DEFAULT_BOOTSTRAP_SAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
    seed: int = 0,
) -> Interval:
    """Point estimate and percentile CI of ``statistic`` over pooled scores, resampling within tasks.

    :param scores_per_task: one sequence of per-run scores per task (the strata; sizes may differ).
    :param statistic: a function ``f(array, axis=None)`` that reduces along ``axis`` (default :func:`iqm`).
    :param n_boot: number of bootstrap replicates.
    :param confidence: coverage of the interval, in (0, 1).
    :param seed: seed of the ``np.random.Generator`` drawing the resamples.
    """
    _check_bootstrap_args(n_boot, confidence)
    strata = [_finite(task_scores) for task_scores in scores_per_task]
    strata = [stratum for stratum in strata if stratum.size > 0]
    if not strata:
        return Interval(float("nan"), float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    estimate = float(statistic(np.concatenate(strata), axis=None))
    pooled = np.concatenate([_resample(stratum, n_boot, rng) for stratum in strata], axis=1)
    return _percentile_interval(estimate, np.asarray(statistic(pooled, axis=1)), confidence)


def difference_bootstrap_ci(
    x: Sequence[float],
    y: Sequence[float],
    statistic: Callable[..., np.ndarray] = iqm,
    n_boot: int = DEFAULT_BOOTSTRAP_SAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
    seed: int = 0,
) -> Interval:
    """Point estimate and percentile CI of ``statistic(x) - statistic(y)`` on one task, each group
    resampled with replacement on its own (the runs of two rows are independent seeds).

    :param x: per-run scores of the first group.
    :param y: per-run scores of the second group.
    :param statistic: a function ``f(array, axis=None)`` that reduces along ``axis`` (default :func:`iqm`).
    :param n_boot: number of bootstrap replicates.
    :param confidence: coverage of the interval, in (0, 1).
    :param seed: seed of the ``np.random.Generator`` drawing the resamples.
    """
    _check_bootstrap_args(n_boot, confidence)
    x_arr, y_arr = _finite(x), _finite(y)
    if x_arr.size == 0 or y_arr.size == 0:
        return Interval(float("nan"), float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    estimate = float(statistic(x_arr, axis=None)) - float(statistic(y_arr, axis=None))
    replicates = statistic(_resample(x_arr, n_boot, rng), axis=1) - statistic(
        _resample(y_arr, n_boot, rng), axis=1
    )
    return _percentile_interval(estimate, np.asarray(replicates), confidence)


def _pairwise_improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 along the last axis pair: x (..., n), y (..., m) -> (...)."""
    greater = (x[..., :, None] > y[..., None, :]).mean(axis=(-2, -1))
    equal = (x[..., :, None] == y[..., None, :]).mean(axis=(-2, -1))
    return greater + 0.5 * equal


def probability_of_improvement(
    x_per_task: Sequence[Sequence[float]],
    y_per_task: Sequence[Sequence[float]],
    n_boot: int = DEFAULT_BOOTSTRAP_SAMPLES,
    confidence: float = DEFAULT_CONFIDENCE,
    seed: int = 0,
) -> Interval:
    """Average over tasks of P(X > Y) + P(X = Y) / 2 (Agarwal et al. 2021), with a stratified bootstrap CI.

    Higher scores are taken as better: negate both groups for a lower-is-better metric.

    :param x_per_task: per task, per-run scores of the algorithm under test.
    :param y_per_task: per task, per-run scores of the algorithm it is compared with (same task order).
    """
    _check_bootstrap_args(n_boot, confidence)
    if len(x_per_task) != len(y_per_task):
        raise ValueError(
            f"x_per_task and y_per_task need the same number of tasks: {len(x_per_task)} != {len(y_per_task)}"
        )
    pairs = [(_finite(x), _finite(y)) for x, y in zip(x_per_task, y_per_task, strict=True)]
    pairs = [(x, y) for x, y in pairs if x.size and y.size]
    if not pairs:
        return Interval(float("nan"), float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    estimate = float(np.mean([_pairwise_improvement(x, y) for x, y in pairs]))
    per_task = [_pairwise_improvement(_resample(x, n_boot, rng), _resample(y, n_boot, rng)) for x, y in pairs]
    replicates = np.mean(per_task, axis=0)
    return _percentile_interval(estimate, replicates, confidence)
