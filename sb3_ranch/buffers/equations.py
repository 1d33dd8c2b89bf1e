"""The paper's sample-value equations (4)-(6) as pure vectorised functions (see docs/replay_buffer.md).

Symbols: ``e_i`` / ``sigma_i`` TD error (eq. (3), computed by the algorithm), ``y_i`` priority,
``m_i`` selection count, ``n`` mean priority of the ER.

:func:`value_probabilities` and :func:`eviction_probabilities` are eqs. (4) and (5) as the paper writes them,
normalised. The buffer never builds these vectors: it draws from the same distributions with the
unnormalised weights (:func:`value_weights`, :func:`eviction_log_weights`), and the tests check its draws
against these two.
"""

from __future__ import annotations

import numpy as np


def td_priority(td_errors: np.ndarray, offset: float, exponent: float) -> np.ndarray:
    """Priority ``y_i = (|e_i| + beta) ** chi``: the TD-error factor of eq. (4).

    :param td_errors: TD errors sigma (eq. (3)); the sign is ignored.
    :param offset: beta of eq. (4) (``admission_offset``), >= 0.
    :param exponent: chi of eq. (4) (``admission_exponent``), >= 0.
    """
    return (np.abs(np.asarray(td_errors, dtype=np.float64)) + offset) ** exponent


def value_weights(priority: np.ndarray, counts: np.ndarray, count_offset: float) -> np.ndarray:
    """Numerator of eq. (4): ``(e_i + beta) ** chi * log(phi + m_i)`` with ``priority = (e_i + beta) ** chi``.

    The paper's denominator ``sum_j (e_j + beta)^chi * sum_j (phi + m_j)`` is constant in ``i`` but does
    not make ``p`` sum to 1, so callers normalise by the sum of these numerators instead
    (:func:`value_probabilities`). ``phi > 1`` keeps ``log(phi + m_i) > 0`` for ``m_i = 0``.

    :param priority: ``(e_i + beta) ** chi``.
    :param counts: selection counts ``m_i`` (>= 0).
    :param count_offset: phi (``count_offset``), > 1.
    """
    return priority * np.log(count_offset + counts)


def value_probabilities(priority: np.ndarray, counts: np.ndarray, count_offset: float) -> np.ndarray:
    """Eq. (4), normalised: ``p(i) = value_weights_i / sum_j value_weights_j``."""
    weights = value_weights(priority, counts, count_offset)
    return weights / weights.sum()


def eviction_log_weights(
    initial_priority: np.ndarray, scale: float, exponent: float, offset: float
) -> np.ndarray:
    """Log-numerator of eq. (5): ``-eta * (y_i + mu) ** w`` (``y_i`` the initial priority).

    :param initial_priority: ``y_i`` at admission (or at the latest refresh).
    :param scale: eta (``eviction_scale``), >= 0.
    :param exponent: w (``eviction_exponent``), >= 0.
    :param offset: mu (``eviction_offset``), >= 0.
    """
    return -scale * (np.asarray(initial_priority, dtype=np.float64) + offset) ** exponent


def eviction_probabilities(
    initial_priority: np.ndarray, scale: float, exponent: float, offset: float
) -> np.ndarray:
    """Eq. (5): ``qp(i) = exp(-eta (y_i + mu)^w) / sum_j exp(-eta (y_j + mu)^w)`` (a softmin)."""
    log_weights = eviction_log_weights(initial_priority, scale, exponent, offset)
    weights = np.exp(log_weights - log_weights.max())
    return weights / weights.sum()


def balanced_priority(
    priority: np.ndarray, mean_priority: float, weight: float, epsilon: float
) -> np.ndarray:
    """Eq. (6): ``pp_i = 1 / (z / (y_i + eps) + (1 - z) / (n + eps))``, a weighted harmonic mean of the
    priority and the mean priority (z = 1: proportional to ``y_i + eps``; z = 0: uniform).

    :param priority: current priorities ``y_i``.
    :param mean_priority: ``n``, the mean priority of the ER.
    :param weight: z (``balance_weight``) in [0, 1].
    :param epsilon: eps (``balance_epsilon``), > 0.
    """
    return 1.0 / (weight / (priority + epsilon) + (1.0 - weight) / (mean_priority + epsilon))


def thinning_probabilities(
    priority: np.ndarray, expected: float, floor: float, iterations: int = 40
) -> np.ndarray:
    """Inclusion probabilities of unbiased thinning admission: ``pi_i = clip(c * y_i, floor, 1)``, ``c``
    solved so that ``sum_i pi_i = expected`` (a variant, not the paper's: docs/replay_buffer.md, "Variants").

    ``f(c) = sum_i clip(c y_i, floor, 1)`` is continuous, non-decreasing and piecewise linear in ``c``:
    ``iterations`` bisection steps locate its linear piece, one exact linear solve on that piece gives ``c``
    (``sum pi`` matches ``expected`` to rounding). Vectorised over the staged transitions.

    :param priority: priorities ``y_i >= 0`` of the staged transitions (eq. (4)'s TD-error factor).
    :param expected: target ``sum pi`` (``admission_ratio * K``), in ``[floor * K, K]`` (clipped into it).
    :param floor: ``pi_min`` in (0, 1]: every transition keeps at least this chance (caps ``1 / pi``).
    :param iterations: bisection steps before the exact solve.
    :return: ``pi`` of the same shape, in ``[floor, 1]``.
    """
    y = np.asarray(priority, dtype=np.float64)
    n = y.size
    expected = float(np.clip(expected, floor * n, n))
    positive = y > 0.0
    n_positive = int(positive.sum())
    if expected >= n or n_positive == 0 or expected <= floor * n:
        return np.full(n, expected / n if n else 1.0)
    if floor * (n - n_positive) + n_positive <= expected:  # zero priorities must carry the rest
        pi = np.ones(n)
        pi[~positive] = (expected - n_positive) / (n - n_positive)
        return pi
    low, high = 0.0, 1.0 / y[positive].min()  # f(low) = floor * n < expected <= f(high)
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        if np.clip(mid * y, floor, 1.0).sum() < expected:
            low = mid
        else:
            high = mid
    scaled = 0.5 * (low + high) * y
    middle = (scaled > floor) & (scaled < 1.0)
    if middle.any():  # exact c on this linear piece of f (kept if the piece is the right one)
        fixed = floor * (scaled <= floor).sum() + (scaled >= 1.0).sum()
        pi = np.clip((expected - fixed) / y[middle].sum() * y, floor, 1.0)
        if abs(pi.sum() - expected) <= 1e-9 * expected:
            return pi
    return np.clip(high * y, floor, 1.0)
