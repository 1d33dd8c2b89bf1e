"""numpy's float64 summation order, compiled: the sums of a kernel that must give numpy's bits.

``np.add.reduce`` (``ndarray.sum``, ``mean``) over a contiguous float64 axis adds pairwise: fewer than 8
values one by one, up to 128 values in 8 interleaved partial sums combined as
``((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))`` and then the rest one by one, longer runs split in
two halves (a multiple of 8 first); the result starts from 0.0, so a sum of ``-0.0`` is ``0.0``.
:func:`numpy_sum` repeats that order. Over the rows of a 2-D array of two columns or more (``axis=0``,
the columns being the inner loop) numpy adds row after row from 0.0: :func:`numpy_column_sums`. A
kernel that sums through them keeps seeded results bit-identical (``tests/envs/test_sums.py`` compares
both with numpy on random arrays, contiguous and strided).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: numpy's ``PW_BLOCKSIZE``: the longest run summed in one block of 8 partial sums
PAIRWISE_BLOCK = 128


@njit(cache=True)
def _block_sum(values: np.ndarray, start: int, n: int) -> float:  # pragma: no cover - compiled
    """numpy's ``pairwise_sum`` of a run of at most :data:`PAIRWISE_BLOCK` values."""
    if n < 8:
        total = 0.0
        for i in range(start, start + n):
            total += values[i]
        return total
    r = values[start : start + 8].copy()
    i = 8
    while i < n - n % 8:
        for lane in range(8):
            r[lane] += values[start + i + lane]
        i += 8
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for q in range(i, n):
        total += values[start + q]
    return total


@njit(cache=True)
def numpy_sum(values: np.ndarray) -> float:  # pragma: no cover - compiled
    """``np.add.reduce(values)`` of a 1-D float64 array, in numpy's order (module docs).

    numpy's split of long runs is recursive; here it walks an explicit stack (numba's on-disk cache
    cannot load a recursive function), halves first-left, each run's two sums added when both are done.
    """
    n = values.shape[0]
    if n <= PAIRWISE_BLOCK:
        return 0.0 + _block_sum(values, 0, n)
    depth = 64  # each split halves the run: far more levels than any array has
    run_start, run_length = np.empty(depth, np.int64), np.empty(depth, np.int64)
    stage, sums = np.empty(depth, np.int64), np.empty(depth + 1)
    run_start[0], run_length[0], stage[0] = 0, n, 0
    top, n_sums = 1, 0
    while top:
        start, length = run_start[top - 1], run_length[top - 1]
        half = length // 2
        half -= half % 8
        if length <= PAIRWISE_BLOCK:
            top -= 1
            sums[n_sums] = _block_sum(values, start, length)
            n_sums += 1
        elif stage[top - 1] < 2:  # then the first half (stage 0), the second half (stage 1)
            first = stage[top - 1] == 0
            stage[top - 1] += 1
            run_start[top] = start if first else start + half
            run_length[top] = half if first else length - half
            stage[top] = 0
            top += 1
        else:  # both halves summed: left + right, as numpy's recursion returns
            top -= 1
            n_sums -= 1
            sums[n_sums - 1] = sums[n_sums - 1] + sums[n_sums]
    return 0.0 + sums[0]


@njit(cache=True)
def numpy_column_sums(values: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """``np.add.reduce(values, axis=0)`` of an ``(n, k)`` float64 array (positions, velocities): for
    ``k >= 2`` numpy adds the rows one after another, from 0.0 (module docs); one column is a 1-D sum."""
    out = np.zeros(values.shape[1])
    if values.shape[1] == 1:
        out[0] = numpy_sum(values[:, 0].copy())
        return out
    for i in range(values.shape[0]):
        for c in range(values.shape[1]):
            out[c] += values[i, c]
    return out


@njit(cache=True)
def numpy_column_means(values: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """``values.mean(axis=0)`` of an ``(n, k)`` float64 array: :func:`numpy_column_sums` divided by ``n``,
    as numpy's mean divides its sum by the count."""
    return numpy_column_sums(values) / values.shape[0]
