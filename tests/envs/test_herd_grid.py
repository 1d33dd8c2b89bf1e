"""The herd model's grid neighbour search gives the same bits as its all-pairs loop."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.envs.config import HerdConfig
from sb3_ranch.envs.herd import Herd
from sb3_ranch.envs.kernels import herd_kernel


def herd_outputs(herd: Herd, pos, vel, robots, noise, graze_u, grid_min: int) -> list[np.ndarray]:
    n, m = len(pos), len(robots)
    heading = herd.heading.copy()
    out = [np.zeros((n, 2)), np.zeros((n, m)), np.zeros((n, m), bool), np.zeros(n, bool)]
    herd_kernel(
        pos, vel, heading, herd.flight_radius, robots, noise, graze_u, np.zeros(n, bool), np.zeros((n, 2)),
        herd.params, *out, grid_min,
    )  # fmt: skip
    return [heading, *out]


@pytest.mark.parametrize(("n", "spread", "config"), [
    (200, 12.0, HerdConfig()),  # a tight herd: ties of the cells, many followers
    (120, 60.0, HerdConfig()),  # stragglers: the k-nearest search widens over many cells
    (60, 3.0, HerdConfig(n_neighbours=40, repulsion_radius=0.5, follow_radius=6.0)),
    (50, 8.0, HerdConfig(n_neighbours=1, follow_radius=0.0)),
])  # fmt: skip
def test_grid_equals_all_pairs(n, spread, config):
    rng = np.random.default_rng(n)
    herd = Herd(config, n, 3, rng)
    pos = 50.0 + rng.normal(0.0, spread, (n, 2))
    pos[:4] = pos[4:8] + np.array([config.repulsion_radius, 0.0])  # animals exactly a radius apart
    pos[8:12] = pos[12:16] + np.array([0.0, config.follow_radius])
    pos[16] = pos[17]  # two animals on the same spot
    vel = rng.normal(0.0, 0.5, (n, 2))
    robots = 50.0 + rng.normal(0.0, spread, (3, 2))
    noise, graze_u = rng.normal(size=(n, 2)), rng.random(n)
    grid = herd_outputs(herd, pos, vel, robots, noise, graze_u, grid_min=0)
    all_pairs = herd_outputs(herd, pos, vel, robots, noise, graze_u, grid_min=10**9)
    for got, expected in zip(grid, all_pairs, strict=True):
        np.testing.assert_array_equal(got, expected)
    assert not np.array_equal(grid[1], 0.0)
