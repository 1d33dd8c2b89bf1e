"""A vectorised sum tree: batched prefix-sum search and batched leaf updates, O(log N) per item.

The tree is a flat ``float64`` array of length ``2 * P`` (``P`` the next power of two >= capacity):
node ``i`` has children ``2 i`` and ``2 i + 1``, the root is node 1 and leaf ``j`` is node ``P + j``.
Padding leaves (``j >= capacity``) stay zero and are never returned. Parents are always recomputed as
``left + right`` (never updated by deltas), so repeated updates do not accumulate rounding drift and a
full :meth:`SumTree.rebuild` gives bit-identical nodes.

The two kernels (``find`` and ``update``) are compiled with numba: a batch of 128 costs some 10-30 us
at N = 1e5-1e6 (see docs/benchmarks.md), against ~50-60 us (find) and ~60-185 us (update) for the
equivalent level-by-level numpy code.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_ranch._validation import is_integer


@numba.njit(cache=True, nogil=True)
def _update_kernel(tree: np.ndarray, n_leaves: int, indices: np.ndarray, values: np.ndarray) -> None:
    """Write ``values`` into the leaves ``indices`` and recompute every ancestor (last write wins)."""
    for k in range(indices.shape[0]):
        node = indices[k] + n_leaves
        tree[node] = values[k]
        node //= 2
        while node >= 1:
            tree[node] = tree[2 * node] + tree[2 * node + 1]
            node //= 2


@numba.njit(cache=True, nogil=True)
def _find_kernel(tree: np.ndarray, depth: int, prefix_sums: np.ndarray, out: np.ndarray) -> None:
    """For each prefix sum ``u``, the leaf ``j`` with ``sum(leaves[:j]) <= u < sum(leaves[:j + 1])``.

    All searches descend together, one tree level at a time, without branches: the loads of different
    searches are independent, so the CPU overlaps their cache misses (about 2x faster than one search
    after another at N = 1e5-1e6). A right subtree of zero mass always sends the search left, so a ``u``
    at or above the total because of rounding still lands on a positive leaf, never on padding.
    """
    n = prefix_sums.shape[0]
    node = np.ones(n, dtype=np.int64)
    u = prefix_sums.copy()
    for _ in range(depth):
        for k in range(n):
            left_child = 2 * node[k]
            left = tree[left_child]
            go_right = (u[k] >= left) & (tree[left_child + 1] > 0.0)
            u[k] -= left * go_right
            node[k] = left_child + go_right
    leaf_offset = 1 << depth
    for k in range(n):
        out[k] = node[k] - leaf_offset


@numba.njit(cache=True, nogil=True)
def assign_with_delta(array: np.ndarray, indices: np.ndarray, values: np.ndarray) -> float:
    """``array[indices] = values`` in order (the last duplicate wins); returns the change of its sum."""
    delta = 0.0
    for k in range(indices.shape[0]):
        delta += values[k] - array[indices[k]]
        array[indices[k]] = values[k]
    return delta


@numba.njit(cache=True, nogil=True)
def add_one_at(counts: np.ndarray, indices: np.ndarray) -> None:
    """``np.add.at(counts, indices, 1)`` (repeated indices counted each time) as one compiled loop."""
    for k in range(indices.shape[0]):
        counts[indices[k]] += 1


class SumTree:
    """Sum tree over ``capacity`` non-negative leaves.

    :param capacity: number of leaves (>= 1).
    """

    def __init__(self, capacity: int) -> None:
        if not is_integer(capacity) or capacity < 1:
            raise ValueError(f"capacity must be an integer >= 1, got {capacity!r}")
        self.capacity = int(capacity)
        self.depth = max(self.capacity - 1, 0).bit_length()
        self.n_leaves = 1 << self.depth
        self.tree = np.zeros(2 * self.n_leaves, dtype=np.float64)

    @property
    def total(self) -> float:
        """Sum of all leaves."""
        return float(self.tree[1])

    @property
    def leaves(self) -> np.ndarray:
        """Read-only view of the ``capacity`` leaf values."""
        view = self.tree[self.n_leaves : self.n_leaves + self.capacity]
        view.flags.writeable = False
        return view

    def get(self, indices: np.ndarray) -> np.ndarray:
        """Leaf values at ``indices`` (a copy)."""
        return self.tree[self.n_leaves + np.asarray(indices, dtype=np.int64)]

    def update(self, indices: np.ndarray, values: np.ndarray) -> None:
        """Set ``leaves[indices] = values`` in one batched pass; duplicates: the last one wins.

        :param indices: leaf indices in ``[0, capacity)``.
        :param values: finite non-negative leaf values, same length as ``indices``.
        """
        indices = np.ascontiguousarray(indices, dtype=np.int64).reshape(-1)
        values = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
        if indices.shape != values.shape:
            raise ValueError(
                f"indices and values must have the same length, got {indices.size} and {values.size}"
            )
        if indices.size == 0:
            return
        if indices.min() < 0 or indices.max() >= self.capacity:
            raise ValueError(
                f"indices must lie in [0, {self.capacity}), got range [{indices.min()}, {indices.max()}]"
            )
        if not (np.isfinite(values).all() and values.min() >= 0.0):
            raise ValueError("values must be finite and >= 0")
        _update_kernel(self.tree, self.n_leaves, indices, values)

    def assign(self, indices: np.ndarray, values: np.ndarray) -> None:
        """:meth:`update` without the checks, for callers that guarantee valid int64 indices and values."""
        _update_kernel(self.tree, self.n_leaves, indices, np.ascontiguousarray(values, dtype=np.float64))

    def rebuild(self, values: np.ndarray) -> None:
        """Replace all leaves at once (O(N), vectorised level by level); leaves past ``len(values)`` are 0.

        :param values: at most ``capacity`` finite non-negative leaf values.
        """
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        if values.size > self.capacity:
            raise ValueError(f"at most {self.capacity} values, got {values.size}")
        if values.size and not (np.isfinite(values).all() and values.min() >= 0.0):
            raise ValueError("values must be finite and >= 0")
        tree, size = self.tree, self.n_leaves
        tree[size : size + values.size] = values
        tree[size + values.size :] = 0.0
        while size > 1:
            tree[size // 2 : size] = tree[size : 2 * size : 2] + tree[size + 1 : 2 * size : 2]
            size //= 2

    def find(self, prefix_sums: np.ndarray) -> np.ndarray:
        """Batched prefix-sum search: the leaf whose cumulative interval contains each value.

        :param prefix_sums: values in ``[0, total)``.
        :return: int64 leaf indices, same shape as ``prefix_sums``.
        """
        prefix_sums = np.ascontiguousarray(prefix_sums, dtype=np.float64)
        out = np.empty(prefix_sums.shape, dtype=np.int64)
        if self.tree[1] <= 0.0:
            raise ValueError("cannot search a sum tree whose total is 0")
        _find_kernel(self.tree, self.depth, prefix_sums.reshape(-1), out.reshape(-1))
        return out

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` i.i.d. leaf indices, each drawn with probability ``leaf / total``."""
        return self.find(rng.random(n) * self.tree[1])

    def sample_distinct(self, n: int, rng: np.random.Generator, max_rounds: int = 32) -> np.ndarray:
        """Up to ``n`` distinct leaves drawn without replacement (successive sampling), in batched rounds.

        Each round draws the missing number of items i.i.d., keeps the new distinct ones and zeroes their
        leaves for the next round; the leaves are restored afterwards. Conditioned on the set drawn so far,
        each round samples the rest in proportion to the remaining mass, as sequential sampling without
        replacement does. Fewer than ``n`` items come back only when the positive leaves run out or
        ``max_rounds`` rounds did not suffice (extremely concentrated masses); callers handle the shortfall.

        :param n: number of distinct leaves wanted.
        :param rng: the generator to draw from.
        :param max_rounds: bound on the number of batched rounds.
        :return: int64 leaf indices (distinct, at most ``n``).
        """
        n = min(int(n), self.capacity)
        picked: list[np.ndarray] = []
        saved: list[np.ndarray] = []
        n_picked = 0
        for _ in range(max_rounds):
            if n_picked >= n or self.tree[1] <= 0.0:
                break
            fresh = np.unique(self.sample(n - n_picked, rng))
            values = self.get(fresh)
            fresh, values = fresh[values > 0.0], values[values > 0.0]
            picked.append(fresh)
            saved.append(values)
            n_picked += fresh.size
            _update_kernel(self.tree, self.n_leaves, fresh, np.zeros(fresh.size))
        if not picked:
            return np.empty(0, dtype=np.int64)
        indices = np.concatenate(picked)
        _update_kernel(self.tree, self.n_leaves, indices, np.concatenate(saved))
        return indices[:n]

    def __repr__(self) -> str:
        return f"SumTree(capacity={self.capacity}, total={self.total:.6g})"
