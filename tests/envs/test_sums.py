"""numpy_sum, numpy_column_sums and TermSums add in numpy's order: the same bits as numpy's own sums."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs.core.scenario import TermSums
from sb3_ranch.envs.core.sums import numpy_column_means, numpy_column_sums, numpy_sum


@pytest.mark.parametrize("n", [*range(0, 140), 255, 256, 257, 1000, 4097])
def test_numpy_sum_gives_numpys_bits(n):
    rng = np.random.default_rng(n)
    for trial in range(20):
        values = rng.normal(size=n) * 10.0 ** rng.integers(-6, 6, size=n)
        if trial % 4 == 0:
            values[rng.random(n) < 0.3] = -0.0
        expected = np.add.reduce(values)
        assert np.float64(numpy_sum(values)).tobytes() == np.float64(expected).tobytes()


def test_a_sum_of_negative_zeros_is_positive_zero_as_in_numpy():
    assert np.signbit(np.add.reduce(np.array([-0.0, -0.0]))) == np.signbit(numpy_sum(np.array([-0.0, -0.0])))
    assert not np.signbit(numpy_sum(np.array([-0.0])))


@pytest.mark.parametrize("n", [1, 2, 7, 8, 9, 20, 64, 127, 129, 200])
@pytest.mark.parametrize("columns", [1, 2, 3, 4])
def test_numpy_column_sums_give_numpys_bits_on_contiguous_and_strided_rows(n, columns):
    rng = np.random.default_rng(100 * n + columns)
    for trial in range(20):
        state = rng.normal(size=(n + 4, 2 * columns)) * 10.0 ** rng.integers(-6, 6, size=(n + 4, 2 * columns))
        if trial % 4 == 0:
            state[rng.random(state.shape) < 0.3] = -0.0
        for values in (state[2 : 2 + n, :columns], state[2 : 2 + n, columns:], state[:n, :columns].copy()):
            expected = np.add.reduce(values, axis=0)
            assert numpy_column_sums(values).tobytes() == expected.tobytes()
            assert numpy_column_means(values).tobytes() == values.mean(axis=0).tobytes()


def test_term_sums_add_each_term_in_step_order_with_numpys_bits():
    """TermSums gives the per-term left fold of the step arrays (signed zeros, int and bool rows too)."""
    rng = np.random.default_rng(5)
    steps = [
        {
            "float": rng.normal(size=3) * 10.0 ** rng.integers(-8, 8, size=3),
            "zero": np.full(3, -0.0),
            "count": rng.integers(0, 3, size=3),
            "flag": rng.random(3) < 0.5,
        }
        for _ in range(7)
    ]
    sums = TermSums()
    for terms in steps:
        sums.add(terms)
    expected = {}
    for terms in steps:
        for name, value in terms.items():
            expected[name] = expected[name] + value if name in expected else np.asarray(value, np.float64)
    got = sums.lists()
    assert list(got) == list(expected)
    for name, value in expected.items():
        assert np.array(got[name]).tobytes() == value.tobytes()
    assert np.signbit(got["zero"]).all()


def test_term_sums_reject_other_terms_within_a_decision():
    sums = TermSums()
    sums.add({"a": np.zeros(2), "b": np.ones(2)})
    with pytest.raises(ValueError, match="reward terms changed"):
        sums.add({"b": np.ones(2), "a": np.zeros(2)})
