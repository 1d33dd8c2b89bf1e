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

from sb3_ranch.envs.core.entity_obs import (
    LOCAL_FEATURES,
    Block,
    entity_block,
    entity_slots_kernel,
    kept_features,
    local_feature_columns,
    local_features_kernel,
)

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


def write_common_blocks(
    layout_views: dict[str, np.ndarray],
    robot_pos: np.ndarray,
    robot_vel: np.ndarray,
    cattle_pos: np.ndarray,
    cattle_vel: np.ndarray,
    herd_centre: np.ndarray,
    time_left: float,
    size: float,
    vmax: float,
) -> None:
    """Fill ``self``, ``teammates``, ``herd`` and ``cattle`` (module docs).

    :param layout_views: block name -> ``(n_robots, n_slots, n_features)`` view into the observation buffer
    :param herd_centre: ``(2,)`` the herd's centre of mass (m)
    :param time_left: ``1 - 2 * steps / max_cycles``
    """
    half, m = size / 2.0, len(robot_pos)
    own = layout_views["self"][:, 0]
    own[:, :2] = (robot_pos - half) / half
    own[:, 2:4] = robot_vel / vmax
    own[:, 4] = time_left
    everyone = np.ones(m, dtype=np.bool_)
    entity_slots_kernel(
        robot_pos, robot_pos, robot_vel / (2.0 * vmax), everyone, True, True, size, layout_views["teammates"]
    )
    herd = layout_views["herd"][:, 0]
    herd[:, :2] = (herd_centre - robot_pos) / size
    herd[:, 2:4] = cattle_vel.mean(axis=0) / vmax
    gap = cattle_pos - herd_centre
    herd[:, 4] = np.hypot(gap[:, 0], gap[:, 1]).mean() / (size / 4.0)
    animals = np.ones(len(cattle_pos), dtype=np.bool_)
    entity_slots_kernel(
        robot_pos, cattle_pos, cattle_vel / vmax, animals, False, False, size, layout_views["cattle"]
    )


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
