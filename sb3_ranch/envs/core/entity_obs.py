"""Entity-slot observations (``role_hints="local"`` and ``"none"``): blocks of slots sorted by distance.

Each block lists one kind of entity (teammates, nearest animals, waypoints, predators, runaways) seen from
one robot: a fixed number of slots, nearest entity first, each slot ``[relative x, relative y, features...,
present]`` with positions divided by the pasture size; slots without an entity (fewer teammates, a visited
waypoint, a runaway not loose) are all zeros, ``present`` included. A block of one slot without ``present``
(the robot itself, the herd summary, the pen) is a plain feature group. :class:`ObsLayout` names the
blocks and their columns, so that scripted controllers and tests read an observation by name.

The ``local`` level adds, per target slot, what the robot can compute from the slots it observes
(:func:`target_local_features`): its distance to the target, the share of its teammates that are closer
to it and the unit vector toward it (a relative position of a few hundredths is hard for a network to
read; its direction is not). Nothing here assigns targets to robots.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

PRESENT = "present"
#: the features :func:`target_local_features` adds per target slot at ``role_hints="local"``
LOCAL_FEATURES = ("distance", "closer_teammates", "unit_x", "unit_y")
#: the local features that compare teammates' positions with the robot's own (``local_teammate_features``)
TEAMMATE_COMPARISONS = ("closer_teammates", "left_teammates")


def kept_features(features: tuple[str, ...], teammate_features: bool) -> tuple[str, ...]:
    """``features`` without :data:`TEAMMATE_COMPARISONS` unless ``teammate_features``."""
    return features if teammate_features else tuple(f for f in features if f not in TEAMMATE_COMPARISONS)


def select_features(values: np.ndarray, features: tuple[str, ...], kept: tuple[str, ...]) -> np.ndarray:
    """The last-axis columns of ``values`` (one per name in ``features``) named in ``kept``, in order."""
    return values if kept == features else values[..., [features.index(name) for name in kept]]


@dataclass(frozen=True)
class Block:
    """One group of columns: ``n_slots`` slots of the named ``features`` each.

    :param name: block name (``"teammates"``, ``"waypoints"``, ...)
    :param n_slots: slots in the block (0 allowed: the block is empty)
    :param features: column names of one slot, in order (``"present"`` last for entity blocks)
    """

    name: str
    n_slots: int
    features: tuple[str, ...]

    @property
    def width(self) -> int:
        """Columns of the block."""
        return self.n_slots * len(self.features)


class ObsLayout:
    """The blocks of an observation vector in order, with their column ranges.

    :param blocks: the blocks, first columns first
    """

    def __init__(self, blocks: Sequence[Block]) -> None:
        names = [block.name for block in blocks]
        if len(set(names)) != len(names):
            raise ValueError(f"block names must be distinct, got {names}")
        self.blocks = tuple(blocks)
        self._start: dict[str, int] = {}
        start = 0
        for block in self.blocks:
            self._start[block.name] = start
            start += block.width
        self.dim = start

    def __contains__(self, name: str) -> bool:
        return name in self._start

    def block(self, name: str) -> Block:
        """The block called ``name``."""
        return self.blocks[list(self._start).index(name)]

    def columns(self, name: str) -> slice:
        """The column range of block ``name``."""
        return slice(self._start[name], self._start[name] + self.block(name).width)

    def position_columns(self) -> list[int]:
        """The ``rel_x`` column of every slot that starts with a relative position (``rel_x``, ``rel_y``), in
        column order: the entities a robot can take range and bearing of."""
        columns = []
        for block in self.blocks:
            if block.features[:2] == ("rel_x", "rel_y"):
                start, width = self._start[block.name], len(block.features)
                columns += [start + slot * width for slot in range(block.n_slots)]
        return columns

    def view(self, obs: np.ndarray, name: str) -> np.ndarray:
        """Block ``name`` of observations ``(..., dim)`` as ``(..., n_slots, n_features)`` (a view)."""
        block = self.block(name)
        return obs[..., self.columns(name)].reshape(*obs.shape[:-1], block.n_slots, len(block.features))

    def feature(self, obs: np.ndarray, name: str, feature: str) -> np.ndarray:
        """Column ``feature`` of every slot of block ``name``: ``(..., n_slots)``."""
        return self.view(obs, name)[..., self.block(name).features.index(feature)]


def entity_block(name: str, n_slots: int, features: Sequence[str] = ()) -> Block:
    """An entity block: slots ``[rel_x, rel_y, *features, present]``."""
    return Block(name, n_slots, ("rel_x", "rel_y", *features, PRESENT))


@njit(cache=True)
def entity_slots_kernel(
    robot_pos: np.ndarray,
    points: np.ndarray,
    features: np.ndarray,
    present: np.ndarray,
    relative: bool,
    skip_self: bool,
    size: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Write one entity block for every robot: ``out[i, q] = [(p_j - r_i) / size, f_j (- f_i if relative),
    1]`` for the ``q``-th nearest present entity ``j`` of robot ``i`` (a stable sort: ties keep the entity
    order), zeros for slots beyond the present entities.

    :param robot_pos: ``(n_robots, 2)`` (m)
    :param points: ``(n_entities, 2)`` entity positions (m)
    :param features: ``(n_entities, n_features)`` per-entity features, already scaled
    :param present: ``(n_entities,)`` bool: the entity exists now (listed)
    :param relative: subtract robot ``i``'s own row of ``features`` (teammates' relative velocity; needs the
        entities to be the robots)
    :param skip_self: leave entity ``i`` out of robot ``i``'s block (the teammates block)
    :param size: pasture side (m)
    :param out: ``(n_robots, n_slots, 2 + n_features + 1)``
    """
    n_entities, n_features, n_slots = points.shape[0], features.shape[1], out.shape[1]
    distance = np.empty(n_entities)
    for i in range(robot_pos.shape[0]):
        for j in range(n_entities):
            listed = present[j] and not (skip_self and j == i)
            dx, dy = points[j, 0] - robot_pos[i, 0], points[j, 1] - robot_pos[i, 1]
            distance[j] = np.sqrt(dx * dx + dy * dy) if listed else np.inf
        order = np.argsort(distance, kind="mergesort")
        for q in range(n_slots):
            if q < n_entities and distance[order[q]] < np.inf:
                j = order[q]
                out[i, q, 0] = (points[j, 0] - robot_pos[i, 0]) / size
                out[i, q, 1] = (points[j, 1] - robot_pos[i, 1]) / size
                for c in range(n_features):
                    out[i, q, 2 + c] = features[j, c] - features[i, c] if relative else features[j, c]
                out[i, q, 2 + n_features] = 1.0
            else:
                out[i, q, :] = 0.0


def target_local_features(
    target_rel: np.ndarray, target_present: np.ndarray, mate_rel: np.ndarray, mate_present: np.ndarray
) -> np.ndarray:
    """Per target slot, what a robot computes from its own observation: its distance to the target, the
    share of its teammate slots whose teammate is closer to that target and the unit vector toward it
    (``role_hints="local"``; the decentralised controllers compute the same from ``"none"`` observations).

    :param target_rel: ``(..., n_targets, 2)`` target positions relative to the robot (any unit)
    :param target_present: ``(..., n_targets)`` 1 for a listed target, 0 for an empty slot
    :param mate_rel: ``(..., n_mates, 2)`` teammates relative to the robot (the same unit)
    :param mate_present: ``(..., n_mates)`` 1 for a listed teammate
    :return: ``(..., n_targets, 4)``: ``[distance, closer_teammates, unit_x, unit_y]``, zeros for empty
        target slots
    """
    distance = np.hypot(target_rel[..., 0], target_rel[..., 1])
    gap = target_rel[..., :, None, :] - mate_rel[..., None, :, :]  # target minus teammate
    closer = (np.hypot(gap[..., 0], gap[..., 1]) < distance[..., None]) & (mate_present[..., None, :] > 0)
    share = closer.sum(axis=-1) / max(mate_rel.shape[-2], 1)
    on = target_present > 0
    unit = target_rel / np.maximum(distance, 1e-9)[..., None]
    columns = [distance, share, unit[..., 0], unit[..., 1]]
    return np.stack([np.where(on, column, 0.0) for column in columns], axis=-1)


@functools.cache
def local_feature_columns(features: tuple[str, ...]) -> np.ndarray:
    """The positions in :data:`LOCAL_FEATURES` of ``features`` (the columns :func:`local_features_kernel`
    writes), built once per layout."""
    return np.array([LOCAL_FEATURES.index(name) for name in features], dtype=np.int64)


@njit(cache=True)
def local_features_kernel(
    target_rel: np.ndarray,
    target_present: np.ndarray,
    mate_rel: np.ndarray,
    mate_present: np.ndarray,
    columns: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """:func:`target_local_features` for ``(n_robots, n_slots)`` blocks, written into ``out`` ``(n_robots,
    n_slots, len(columns))`` with only the features at ``columns`` (:func:`local_feature_columns`): one
    compiled call per block instead of ~25 numpy calls, with the same arithmetic (``np.hypot``, the count of
    closer teammates over the teammate slots, the unit vector over ``max(distance, 1e-9)``), so the same
    bits."""
    n_robots, n_targets, n_mates = target_rel.shape[0], target_rel.shape[1], mate_rel.shape[1]
    per_mate = max(n_mates, 1)
    values = np.empty(len(LOCAL_FEATURES))
    for i in range(n_robots):
        for q in range(n_targets):
            tx, ty = target_rel[i, q, 0], target_rel[i, q, 1]
            distance = np.hypot(tx, ty)
            closer = 0
            for j in range(n_mates):
                gap = np.hypot(tx - mate_rel[i, j, 0], ty - mate_rel[i, j, 1])
                if gap < distance and mate_present[i, j] > 0:
                    closer += 1
            if target_present[i, q] > 0:
                scale = max(distance, 1e-9)
                values[0], values[1] = distance, closer / per_mate
                values[2], values[3] = tx / scale, ty / scale
            else:
                values[:] = 0.0
            for c in range(columns.shape[0]):
                out[i, q, c] = values[columns[c]]
