"""numpy_sum and numpy_column_sums add in numpy's order: the same bits as np.add.reduce."""

from __future__ import annotations

import numpy as np
import pytest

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
