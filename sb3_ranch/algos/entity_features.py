"""A features extractor for the entity observations (``role_hints="local"`` / ``"none"``): range and bearing.

An entity slot holds the entity's position relative to the robot divided by the pasture size, so a target
a few metres away is a pair of numbers of a few hundredths, and the direction toward it, which is what a
robot steers by, is a ratio of two small numbers: hard for a small MLP to read. The ``local`` level computes
distance and unit vector in the env; this extractor computes the same range and bearing inside the network,
from the slots the robot observes at ``"none"``, for every slot that has a relative position (teammates,
herd centre, cattle, waypoints, predators, runaways, the interception area, the pen, and at ``local``
herding's drive point). It compares no two
slots (no teammate is set against a target), so it adds no coordination feature: it is a change of the
learner's input encoding, not of what the env hands over, and the scripted rows that read the same
observation (``Greedy``, ``Claim``) stay the reference.

Use it through a hyperparameter file (``policy_kwargs: {features_extractor: entity_polar}``); the runner fills
in the columns from the env's layout (``ObsLayout.position_columns``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

#: a slot closer than this (in pasture sizes) has no bearing: its unit vector is zero (empty slots are all 0)
MIN_RANGE = 1e-6


def range_and_bearing(x: th.Tensor, y: th.Tensor) -> list[th.Tensor]:
    """``[range, unit x, unit y]`` of offsets ``(x, y)``; the unit vector is zero below ``MIN_RANGE``."""
    distance = th.sqrt(x * x + y * y)
    inverse = th.where(distance > MIN_RANGE, 1.0 / distance.clamp_min(MIN_RANGE), th.zeros_like(distance))
    return [distance, x * inverse, y * inverse]


class EntityPolarExtractor(BaseFeaturesExtractor):
    """The flat observation followed by every listed slot's range, then its unit vector (x, then y).

    :param observation_space: the robot's ``Box`` observation space
    :param xy_columns: the column of each slot's relative x (its relative y is the next column)
    :param extra_features: features a subclass appends after these (they count in ``features_dim``)
    """

    def __init__(
        self, observation_space: spaces.Box, xy_columns: Sequence[int], extra_features: int = 0
    ) -> None:
        columns = [int(c) for c in xy_columns]
        dim = get_flattened_obs_dim(observation_space)
        if not columns:
            raise ValueError("EntityPolarExtractor needs at least one slot (xy_columns is empty)")
        if min(columns) < 0 or max(columns) + 1 >= dim:
            raise ValueError(f"xy_columns must lie in [0, {dim - 2}] ({dim} columns), got {columns}")
        super().__init__(observation_space, features_dim=dim + 3 * len(columns) + int(extra_features))
        self.xy_columns = columns
        # index tensors move with the module (.to(device)) but stay out of the state dict: they are fixed
        self.register_buffer("_x_index", th.as_tensor(columns, dtype=th.long), persistent=False)
        self.register_buffer("_y_index", th.as_tensor(columns, dtype=th.long) + 1, persistent=False)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        flat = th.flatten(observations, start_dim=1)
        return th.cat([flat, *range_and_bearing(flat[:, self._x_index], flat[:, self._y_index])], dim=1)

    @classmethod
    def layout_kwargs(cls, layout: Any) -> dict[str, Any]:
        """The constructor's columns from an env's ``ObsLayout`` (what the hyperparameter loader passes)."""
        return {"xy_columns": layout.position_columns()}


class HerdCentredPolarExtractor(EntityPolarExtractor):
    """:class:`EntityPolarExtractor` plus every other slot's range and bearing seen from the herd centre.

    A slot's position relative to the robot minus the herd centre's is the entity's position relative to the
    herd centre (the robot's own is minus the herd slot). Seen from there, where each teammate stands around
    the herd is one bearing, where from the robot it is a difference of two. It is a change of origin
    of the robot's own observation, like the range and bearing: it compares no teammate with a target, and
    the scripted rows that read the same observation (``Claim`` spreads its guards around the herd from it)
    stay the reference. An empty slot (all zeros) gets zeros here too.

    :param observation_space: the robot's ``Box`` observation space
    :param xy_columns: the column of each slot's relative x (its relative y is the next column)
    :param centre_column: the herd centre slot's relative x column (one of ``xy_columns``)
    """

    def __init__(self, observation_space: spaces.Box, xy_columns: Sequence[int], centre_column: int) -> None:
        columns = [int(c) for c in xy_columns]
        if int(centre_column) not in columns:
            raise ValueError(f"centre_column {centre_column} is not one of xy_columns {columns}")
        others = [c for c in columns if c != int(centre_column)]
        super().__init__(observation_space, columns, extra_features=3 * len(others))
        self.centre_column = int(centre_column)
        self.register_buffer("_other_x", th.as_tensor(others, dtype=th.long), persistent=False)
        self.register_buffer("_other_y", th.as_tensor(others, dtype=th.long) + 1, persistent=False)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        polar = super().forward(observations)
        flat = th.flatten(observations, start_dim=1)
        x, y = flat[:, self._other_x], flat[:, self._other_y]
        present = ((x != 0) | (y != 0)).to(flat.dtype)
        cx = flat[:, self.centre_column : self.centre_column + 1]
        cy = flat[:, self.centre_column + 1 : self.centre_column + 2]
        dx, dy = (x - cx) * present, (y - cy) * present
        return th.cat([polar, *range_and_bearing(dx, dy)], dim=1)

    @classmethod
    def layout_kwargs(cls, layout: Any) -> dict[str, Any]:
        """The slot columns and the herd slot's x column, the new origin."""
        return {**super().layout_kwargs(layout), "centre_column": layout.columns("herd").start}
