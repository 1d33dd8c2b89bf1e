"""numpy_sum adds in numpy's pairwise order: the same bits as np.add.reduce for every length."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs.core.sums import numpy_sum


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
