"""The entity-slot observation every scenario shares at ``role_hints="local"`` / ``"none"``, and the state.

Observation blocks in order (:class:`~sb3_ranch.envs.core.entity_obs.ObsLayout`; positions / pasture size,
velocities / top speed, all clipped to [-1, 1]):

- ``self`` (5): own position (centred, / half the size), own velocity, time left (1 at reset, -1 at the end);
- ``teammates`` (n_robots - 1 slots): relative position, velocity relative to mine (/ twice the top speed),
  present; nearest first;
- ``herd`` (5): herd centre relative, herd mean velocity, spread (mean animal-to-centre distance / a quarter
  of the size);
- ``cattle`` (``k_nearest`` slots): relative position, velocity, present; nearest first;
- the scenario's blocks (its module docs), then at ``local`` its per-target local features;
- ``agent_id`` (n_robots) with ``obs_agent_id``.

:func:`body_state` is the part of ``state()`` that every scenario shares.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_ranch.envs.core.entity_obs import (
    LOCAL_FEATURES,
    Block,
    entity_block,
    entity_slots_kernel,
    kept_features,
    local_feature_columns,
    local_features_kernel,
)
from sb3_ranch.envs.core.sums import numpy_column_means, numpy_sum

SELF_FEATURES = ("x", "y", "vx", "vy", "time_left")
HERD_FEATURES = ("rel_x", "rel_y", "vx", "vy", "spread")


def common_blocks(n_robots: int, k_nearest: int) -> list[Block]:
    """The blocks before the scenario's: ``self``, ``teammates``, ``herd``, ``cattle``."""
    return [
        Block("self", 1, SELF_FEATURES),
        entity_block("teammates", n_robots - 1, ("rel_vx", "rel_vy")),
        Block("herd", 1, HERD_FEATURES),
        entity_block("cattle", k_nearest, ("vx", "vy")),
    ]


def agent_id_block(n_robots: int) -> Block:
    """The one-hot robot index (``obs_agent_id``)."""
    return Block("agent_id", 1, tuple(f"robot_{i}" for i in range(n_robots)))


@njit(cache=True)
def common_blocks_kernel(
    own: np.ndarray,
    teammates: np.ndarray,
    herd: np.ndarray,
    cattle: np.ndarray,
    robot_pos: np.ndarray,
    robot_vel: np.ndarray,
    cattle_pos: np.ndarray,
    cattle_vel: np.ndarray,
    herd_centre: np.ndarray,
    time_left: float,
    size: float,
    vmax: float,
) -> None:  # pragma: no cover - compiled
    """Fill the shared blocks ``self``, ``teammates``, ``herd`` and ``cattle`` (module docs) in one compiled
    call: ``own`` and ``herd`` ``(n_robots, 5)`` (the blocks' single slot), ``teammates`` and ``cattle`` slots
    (:func:`~sb3_ranch.envs.core.entity_obs.entity_slots_kernel`). The numpy expressions they replace,
    operation by operation: ``(robot_pos - half) / half``, ``robot_vel / vmax``, the teammates' features
    ``robot_vel / (2 * vmax)``, ``(herd_centre - robot_pos) / size``, ``cattle_vel.mean(axis=0) / vmax``,
    the spread ``hypot(cattle_pos - herd_centre).mean() / (size / 4)`` (both means in numpy's summation
    order, ``core/sums.py``) and the animals' features ``cattle_vel / vmax``.

    :param herd_centre: ``(2,)`` the herd's centre of mass (m)
    :param time_left: ``1 - 2 * steps / max_cycles``
    """
    m, n = robot_pos.shape[0], cattle_pos.shape[0]
    half, mate_scale = size / 2.0, 2.0 * vmax
    mean_vel = numpy_column_means(cattle_vel)
    vx, vy = mean_vel[0] / vmax, mean_vel[1] / vmax
    gap = np.empty(n)
    for j in range(n):
        gap[j] = np.hypot(cattle_pos[j, 0] - herd_centre[0], cattle_pos[j, 1] - herd_centre[1])
    spread = numpy_sum(gap) / n / (size / 4.0)
    for i in range(m):
        own[i, 0], own[i, 1] = (robot_pos[i, 0] - half) / half, (robot_pos[i, 1] - half) / half
        own[i, 2], own[i, 3], own[i, 4] = robot_vel[i, 0] / vmax, robot_vel[i, 1] / vmax, time_left
        herd[i, 0] = (herd_centre[0] - robot_pos[i, 0]) / size
        herd[i, 1] = (herd_centre[1] - robot_pos[i, 1]) / size
        herd[i, 2], herd[i, 3], herd[i, 4] = vx, vy, spread
    everyone, animals = np.ones(m, dtype=np.bool_), np.ones(n, dtype=np.bool_)
    entity_slots_kernel(robot_pos, robot_pos, robot_vel / mate_scale, everyone, True, True, size, teammates)
    entity_slots_kernel(robot_pos, cattle_pos, cattle_vel / vmax, animals, False, False, size, cattle)


def body_state(
    robot_pos: np.ndarray,
    robot_vel: np.ndarray,
    cattle_pos: np.ndarray,
    cattle_vel: np.ndarray,
    predator_pos: np.ndarray,
    time_left: float,
    size: float,
    vmax: float,
) -> np.ndarray:
    """The shared part of ``state()``: every body's position (centred, / half the size), the robots' and
    animals' velocities (/ top speed) and the time left, flat."""
    half = size / 2.0
    positions = (np.vstack([robot_pos, cattle_pos, predator_pos]) - half) / half
    return np.concatenate(
        [positions.ravel(), (np.vstack([robot_vel, cattle_vel]) / vmax).ravel(), [time_left]]
    )


def body_state_dim(n_robots: int, n_cattle: int, n_predators: int) -> int:
    """Length of :func:`body_state`."""
    return 2 * (n_robots + n_cattle + n_predators) + 2 * (n_robots + n_cattle) + 1


def local_block(name: str, n_slots: int, teammate_features: bool = True) -> Block:
    """The ``role_hints="local"`` features of target block ``name``: ``<name>_local``, one slot per target
    (without ``closer_teammates`` unless ``teammate_features``)."""
    return Block(f"{name}_local", n_slots, kept_features(LOCAL_FEATURES, teammate_features))


def write_local_features(
    views: dict[str, np.ndarray],
    name: str,
    target_rel: np.ndarray | None = None,
    features: tuple[str, ...] = LOCAL_FEATURES,
) -> None:
    """Fill ``<name>_local`` from the target block ``name`` and the teammates block of the same robot.

    :param target_rel: ``(n_robots, n_slots, 2)`` the point to reach per slot (relative, / size), if it is
        not the entity itself (interception: ahead of the runaway)
    :param features: the block's features as the layout has them (:func:`local_block`)
    """
    targets, mates, out = views[name], views["teammates"], views[f"{name}_local"]
    rel = targets[..., :2] if target_rel is None else target_rel
    columns = local_feature_columns(features)
    local_features_kernel(rel, targets[..., -1], mates[..., :2], mates[..., -1], columns, out)
