"""Statistics for the comparison: rank-sum tests, IQM with stratified bootstrap CIs, Holm, P(improvement).

The unit of replication is one training run (one seed): every function takes, per task, one score per
run (e.g. a run's success rate over its greedy evaluation episodes).

- **Wilcoxon rank-sum test** (the paper's test): computed with :func:`scipy.stats.mannwhitneyu`, two-sided.
  The Mann-Whitney U test *is* the Wilcoxon rank-sum test (U = W - n1 (n1 + 1) / 2); we use ``mannwhitneyu``
  rather than :func:`scipy.stats.ranksums` because ``ranksums`` always uses the normal approximation without
  tie correction, which is wrong for 5 seeds per group and for success rates full of ties; ``mannwhitneyu``
  with ``method="auto"`` is exact for small samples without ties and asymptotic with tie correction otherwise.
- **IQM** (interquartile mean, Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice"):
  the mean of the middle 50 % of the pooled scores, ``scipy.stats.trim_mean(x, 0.25)`` as in rliable.
- **Stratified bootstrap**: runs are resampled with replacement *within each task* (the strata), the
  statistic is computed on the pooled resample; 95 % percentile intervals, as rliable's default. Seeded.
- **Holm-Bonferroni** step-down correction over a family of p-values.
- **Probability of improvement** P(X > Y) + P(X = Y) / 2 per task (= U / (n m)), averaged over tasks,
  with a stratified bootstrap CI (both groups resampled independently within each task).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

DEFAULT_BOOTSTRAP_SAMPLES = 2000
DEFAULT_CONFIDENCE = 0.95


@dataclass(frozen=True)
class RankSumResult:
    """Two-sided Wilcoxon rank-sum (Mann-Whitney U) test of ``x`` against ``y``.

    :param statistic: U statistic of ``x`` (number of pairs with x > y, ties counting one half).
    :param pvalue: two-sided p-value (``nan`` when a group is empty).
    :param method: ``"exact"``, ``"asymptotic"`` or ``"degenerate"`` (all values equal: p = 1).
    """

    statistic: float
    pvalue: float
    method: str


@dataclass(frozen=True)
class Interval:
    """A point estimate with a confidence interval ``[low, high]``."""

    estimate: float
    low: float
    high: float


def _finite(values: Sequence[float] | np.ndarray) -> np.ndarray:
    array = np.asarray(values, dtype=float).ravel()
    return array[np.isfinite(array)]


def ranksum_test(x: Sequence[float], y: Sequence[float]) -> RankSumResult:
    """Two-sided Wilcoxon rank-sum test via :func:`scipy.stats.mannwhitneyu` (``method="auto"``).

    Non-finite values (e.g. the completion time of a run without a single success) are dropped.

    :param x: scores of the first group (one per run).
    :param y: scores of the second group.
    :return: the U statistic of ``x``, the p-value and the method scipy used.
    """
    x_arr, y_arr = _finite(x), _finite(y)
    if x_arr.size == 0 or y_arr.size == 0:
        return RankSumResult(float("nan"), float("nan"), "empty")
    if np.ptp(np.concatenate([x_arr, y_arr])) == 0.0:
        # Every value equal: no evidence of a difference; scipy's asymptotic formula would divide by 0.
        return RankSumResult(x_arr.size * y_arr.size / 2.0, 1.0, "degenerate")
    has_ties = np.unique(np.concatenate([x_arr, y_arr])).size < x_arr.size + y_arr.size
    method = "asymptotic" if has_ties or max(x_arr.size, y_arr.size) > 8 else "exact"
    result = sps.mannwhitneyu(x_arr, y_arr, alternative="two-sided", method=method)
    return RankSumResult(float(result.statistic), float(result.pvalue), method)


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
