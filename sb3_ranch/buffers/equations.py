"""The paper's sample-value equations (4)-(6) as pure vectorised functions (see docs/replay_buffer.md).

Symbols: ``e_i`` / ``sigma_i`` TD error (eq. (3), computed by the algorithm), ``y_i`` priority,
``m_i`` selection count, ``n`` mean priority of the ER.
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
