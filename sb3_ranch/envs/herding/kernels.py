"""Compiled (numba) pieces of the herding step: distances to the pen, the herd-to-pen distance of the
success rule, the recent-speed spread and the scenario's observation block.

They repeat the numpy code's arithmetic operation by operation, so seeded episodes stay bit-identical
(``benchmarks/env_fingerprint.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_ranch.envs.core.sums import numpy_sum


@njit(cache=True)
def box_distance_kernel(
    pos: np.ndarray, low: np.ndarray, high: np.ndarray, out: np.ndarray
) -> int:  # pragma: no cover - compiled
    """``out[j]``: distance of point ``j`` to the box ``[low, high]`` (0 inside); returns how many points lie
    inside (borders included)."""
    inside = 0
    for j in range(pos.shape[0]):
        ex = low[0] - pos[j, 0]
        ex = ex if ex >= pos[j, 0] - high[0] else pos[j, 0] - high[0]
        ey = low[1] - pos[j, 1]
        ey = ey if ey >= pos[j, 1] - high[1] else pos[j, 1] - high[1]
        out[j] = np.hypot(ex if ex >= 0.0 else 0.0, ey if ey >= 0.0 else 0.0)
        if low[0] <= pos[j, 0] <= high[0] and low[1] <= pos[j, 1] <= high[1]:
            inside += 1
    return inside


@njit(cache=True)
def nearest_mean_distance_kernel(
    pos: np.ndarray, low: np.ndarray, high: np.ndarray, need: int
) -> float:  # pragma: no cover - compiled
    """The mean box distance (:func:`box_distance_kernel`) of the ``need`` points nearest to the box:
    ``np.sort(distances)[:need].sum() / need`` with numpy's summation order (``core/sums.py``)."""
    distances = np.empty(pos.shape[0])
    box_distance_kernel(pos, low, high, distances)
    return numpy_sum(np.sort(distances)[:need]) / need


@njit(cache=True)
def recent_std_kernel(
    history: np.ndarray, last_row: int, window: int, out: np.ndarray
) -> None:  # pragma: no cover
    """Per column of the ring buffer ``history``: the standard deviation of its last ``window`` rows (rows
    ``last_row, last_row - 1, ...`` modulo its length) as ``sqrt(max(E[x^2] - E[x]^2, 0))``."""
    n_rows = history.shape[0]
    for j in range(history.shape[1]):
        total, squares = 0.0, 0.0
        for q in range(window):
            v = history[(last_row - q) % n_rows, j]
            total += v
            squares += v * v
        mean = total / window
        out[j] = np.sqrt(max(squares / window - mean * mean, 0.0))


@njit(cache=True)
def pen_obs_kernel(
    pen_centre: np.ndarray,
    robot_pos: np.ndarray,
    herd_centre: np.ndarray,
    size: float,
    fraction: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Herding's block ``out[i] = [(pen - robot_i) / size, (pen - herd centre) / size, fraction in the pen]``,
    ``out`` ``(n_robots, 5)``."""
    to_pen_x, to_pen_y = (pen_centre[0] - herd_centre[0]) / size, (pen_centre[1] - herd_centre[1]) / size
    for i in range(robot_pos.shape[0]):
        out[i, 0] = (pen_centre[0] - robot_pos[i, 0]) / size
        out[i, 1] = (pen_centre[1] - robot_pos[i, 1]) / size
        out[i, 2], out[i, 3], out[i, 4] = to_pen_x, to_pen_y, fraction
