"""SumTree against brute force: sums, batched updates, prefix search and the sampling distribution."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import chisquare

from sb3_ranch.buffers import SumTree
from sb3_ranch.buffers.sum_tree import add_one_at

PROPERTY = settings(max_examples=60, deadline=None, derandomize=True)

# small integers as floats: every partial sum is exact, so the tree must agree with np.cumsum bit for bit
integer_leaves = st.lists(st.integers(0, 50).map(float), min_size=1, max_size=70)
real_leaves = st.lists(st.floats(0.0, 1e6, allow_nan=False, allow_subnormal=False), min_size=1, max_size=70)


def brute_force_find(leaves: np.ndarray, prefix_sums: np.ndarray) -> np.ndarray:
    return np.searchsorted(np.cumsum(leaves), prefix_sums, side="right")


def assert_internal_nodes_are_sums(tree: SumTree) -> None:
    nodes = np.arange(1, tree.n_leaves)
    np.testing.assert_array_equal(tree.tree[nodes], tree.tree[2 * nodes] + tree.tree[2 * nodes + 1])


@PROPERTY
@given(integer_leaves)
def test_total_and_every_node_are_sums(values):
    tree = SumTree(len(values))
    tree.rebuild(np.array(values))
    assert tree.total == sum(values)
    np.testing.assert_array_equal(tree.leaves, values)
    assert_internal_nodes_are_sums(tree)
    assert (tree.tree[tree.n_leaves + len(values) :] == 0).all()  # padding


@PROPERTY
@given(integer_leaves)
def test_find_matches_cumsum_search(values):
    leaves = np.array(values)
    tree = SumTree(leaves.size)
    tree.rebuild(leaves)
    if leaves.sum() == 0:
        with pytest.raises(ValueError, match="total is 0"):
            tree.find(np.array([0.0]))
        return
    # every half-integer point of [0, total) and the exact interval boundaries
    grid = np.concatenate([np.arange(leaves.sum()) + 0.5, np.cumsum(leaves)[:-1], [0.0]])
    grid = grid[grid < leaves.sum()]
    found = tree.find(grid)
    np.testing.assert_array_equal(found, brute_force_find(leaves, grid))
    assert (leaves[found] > 0).all()
    # at or beyond the total (rounding in callers): still a positive leaf, never padding
    beyond = tree.find(np.array([leaves.sum(), leaves.sum() * (1 + 1e-12) + 1.0]))
    assert (beyond < leaves.size).all() and (leaves[beyond] > 0).all()


@PROPERTY
@given(real_leaves, st.lists(st.tuples(st.integers(0, 69), st.floats(0.0, 1e6)), min_size=0, max_size=40))
def test_batched_update_with_duplicates_equals_sequential_writes_and_rebuild(values, writes):
    capacity = len(values)
    writes = [(i % capacity, v) for i, v in writes]
    tree = SumTree(capacity)
    tree.rebuild(np.array(values))
    expected = np.array(values)
    for index, value in writes:
        expected[index] = value  # the last write wins
    tree.update(np.array([i for i, _ in writes], dtype=np.int64), np.array([v for _, v in writes]))
    np.testing.assert_array_equal(tree.leaves, expected)
    reference = SumTree(capacity)
    reference.rebuild(expected)
    np.testing.assert_array_equal(tree.tree, reference.tree)  # no drift: parents always left + right
    np.testing.assert_allclose(tree.total, expected.sum(), rtol=1e-12)


def test_many_incremental_updates_do_not_drift():
    rng = np.random.default_rng(0)
    tree = SumTree(1000)
    values = np.zeros(1000)
    for _ in range(300):
        idx = rng.integers(0, 1000, 64)
        new = rng.random(64)
        tree.update(idx, new)
        values[idx] = new  # numpy fancy assignment: last duplicate wins too
    reference = SumTree(1000)
    reference.rebuild(values)
    np.testing.assert_array_equal(tree.tree, reference.tree)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(st.lists(st.integers(0, 9).map(float), min_size=2, max_size=40).filter(lambda v: sum(v) > 0))
def test_sampling_distribution_chi_square(values):
    leaves = np.array(values)
    tree = SumTree(leaves.size)
    tree.rebuild(leaves)
    draws = tree.sample(40_000, np.random.default_rng(1))
    counts = np.bincount(draws, minlength=leaves.size)
    assert counts[leaves == 0].sum() == 0
    positive = leaves > 0
    expected = leaves[positive] / leaves.sum() * draws.size
    if positive.sum() > 1:
        assert chisquare(counts[positive], expected).pvalue > 1e-4


def test_sampling_distribution_large_tree_chi_square():
    rng = np.random.default_rng(2)
    leaves = rng.random(100_000) ** 3
    tree = SumTree(leaves.size)
    tree.rebuild(leaves)
    draws = tree.sample(300_000, rng)
    # bin leaves into 50 groups of 2000 so the expected counts are large
    counts = np.bincount(draws // 2000, minlength=50)
    expected = leaves.reshape(50, 2000).sum(axis=1) / leaves.sum() * draws.size
    assert chisquare(counts, expected).pvalue > 1e-4


def test_sample_distinct_is_distinct_and_restores_the_tree():
    rng = np.random.default_rng(3)
    leaves = np.array([0.0, 5.0, 1.0, 0.0, 2.0, 1e-9, 3.0])
    tree = SumTree(leaves.size)
    tree.rebuild(leaves)
    before = tree.tree.copy()
    picked = tree.sample_distinct(4, rng)
    assert picked.size == 4 and np.unique(picked).size == 4 and (leaves[picked] > 0).all()
    np.testing.assert_array_equal(tree.tree, before)
    everything = tree.sample_distinct(10, rng)  # more than the positive leaves: all of them
    np.testing.assert_array_equal(np.sort(everything), np.flatnonzero(leaves))


def test_sample_distinct_first_pick_follows_the_leaves():
    rng = np.random.default_rng(4)
    leaves = np.array([1.0, 2.0, 3.0, 4.0])
    tree = SumTree(4)
    tree.rebuild(leaves)
    firsts = np.array([tree.sample_distinct(1, rng)[0] for _ in range(4000)])
    assert chisquare(np.bincount(firsts, minlength=4), leaves / leaves.sum() * firsts.size).pvalue > 1e-4


def test_capacity_one_and_non_power_of_two():
    tree = SumTree(1)
    tree.update(np.array([0]), np.array([2.5]))
    assert tree.total == 2.5 and tree.find(np.array([0.0, 2.4]))[1] == 0
    tree = SumTree(5)
    assert tree.n_leaves == 8


@pytest.mark.parametrize("capacity", [0, -3, 2.5, True, "7"])
def test_bad_capacity(capacity):
    with pytest.raises(ValueError, match="capacity"):
        SumTree(capacity)


def test_bad_updates():
    tree = SumTree(4)
    with pytest.raises(ValueError, match="same length"):
        tree.update(np.array([0, 1]), np.array([1.0]))
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 4\)"):
        tree.update(np.array([4]), np.array([1.0]))
    with pytest.raises(ValueError, match="finite and >= 0"):
        tree.update(np.array([0]), np.array([-1.0]))
    with pytest.raises(ValueError, match="finite and >= 0"):
        tree.update(np.array([0]), np.array([np.nan]))
    with pytest.raises(ValueError, match="at most 4"):
        tree.rebuild(np.ones(5))


def test_add_one_at_counts_repeats_as_numpy_does():
    rng = np.random.default_rng(0)
    indices = rng.integers(0, 50, size=500)
    expected = np.zeros(50, dtype=np.int64)
    np.add.at(expected, indices, 1)
    counts = np.zeros(50, dtype=np.int64)
    add_one_at(counts, indices)
    np.testing.assert_array_equal(counts, expected)
