"""Compiled (numba) pieces of the patrol step: distances to the targets, waypoints reached, observation slots.

They repeat the numpy code's arithmetic operation by operation (``np.hypot`` for lengths, the same order of
products and sums), so seeded episodes stay bit-identical (``benchmarks/env_fingerprint.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_ranch.envs.core.step_kernels import detect_kernel, reached_kernel


@njit(cache=True)
def distance_matrix_kernel(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """``out[i, j] = |a_i - b_j|`` (``np.hypot``) for points ``a`` ``(n, 2)`` and ``b`` ``(k, 2)``."""
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            out[i, j] = np.hypot(a[i, 0] - b[j, 0], a[i, 1] - b[j, 1])


@njit(cache=True)
def nearest_open_kernel(dist: np.ndarray, is_open: np.ndarray, out: np.ndarray) -> bool:  # pragma: no cover
    """``out[i]`` = the smallest ``dist[i, j]`` over the columns ``j`` with ``is_open[j]``; returns whether
    any column is open (if none, ``out`` is left alone)."""
    any_open = False
    for j in range(is_open.shape[0]):
        any_open = any_open or is_open[j]
    if not any_open:
        return False
    for i in range(dist.shape[0]):
        best = np.inf
        for j in range(dist.shape[1]):
            if is_open[j] and dist[i, j] < best:
                best = dist[i, j]
        out[i] = best
    return True


@njit(cache=True)
def reach_waypoints_kernel(
    dist: np.ndarray, radius: float, visited: np.ndarray, new_waypoints: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Waypoints (the first ``len(visited)`` columns of ``dist``) within ``radius`` of a robot:
    ``new_waypoints[i]`` counts the unvisited ones robot ``i`` reaches; those become visited."""
    n_robots, n_waypoints = dist.shape[0], visited.shape[0]
    for i in range(n_robots):
        new_waypoints[i] = 0
    for j in range(n_waypoints):
        if visited[j]:
            continue
        hit = False
        for i in range(n_robots):
            if dist[i, j] <= radius:
                new_waypoints[i] += 1
                hit = True
        if hit:
            visited[j] = True


@njit(cache=True)
def target_distances_kernel(
    robot_pos: np.ndarray, waypoints: np.ndarray, predator_pos: np.ndarray, dist: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Patrol's ``dist`` ``(n_robots, n_waypoints + n_predators)``: :func:`distance_matrix_kernel` to the
    waypoints, then to the predators."""
    n_waypoints = waypoints.shape[0]
    distance_matrix_kernel(robot_pos, waypoints, dist[:, :n_waypoints])
    distance_matrix_kernel(robot_pos, predator_pos, dist[:, n_waypoints:])


@njit(cache=True)
def patrol_targets_kernel(
    robot_pos: np.ndarray,
    waypoints: np.ndarray,
    predator_pos: np.ndarray,
    was_open: np.ndarray,
    radius: float,
    visited: np.ndarray,
    dist: np.ndarray,
    nearest: np.ndarray,
    new_waypoints: np.ndarray,
) -> bool:  # pragma: no cover - compiled
    """Patrol's targets after a physics step: ``dist`` = :func:`target_distances_kernel`; ``nearest`` =
    each robot's nearest target of those ``was_open`` (:func:`nearest_open_kernel`, whose return value this
    returns); then the waypoints reached (:func:`reach_waypoints_kernel`: ``new_waypoints`` counts them per
    robot, ``visited`` is updated)."""
    target_distances_kernel(robot_pos, waypoints, predator_pos, dist)
    any_open = nearest_open_kernel(dist, was_open, nearest)
    reach_waypoints_kernel(dist, radius, visited, new_waypoints)
    return any_open


@njit(cache=True)
def open_targets_kernel(
    dist: np.ndarray, visited: np.ndarray, active: np.ndarray, is_open: np.ndarray, nearest: np.ndarray
) -> bool:  # pragma: no cover - compiled
    """``is_open`` = the unvisited waypoints, then the active predators; ``nearest`` = each robot's
    distance to its nearest open target in ``dist`` (:func:`nearest_open_kernel`; returns whether any)."""
    n_waypoints = visited.shape[0]
    for j in range(n_waypoints):
        is_open[j] = not visited[j]
    for k in range(active.shape[0]):
        is_open[n_waypoints + k] = active[k]
    return nearest_open_kernel(dist, is_open, nearest)


@njit(cache=True)
def patrol_update_kernel(
    robot_pos: np.ndarray,
    waypoints: np.ndarray,
    predator_pos: np.ndarray,
    cattle_pos: np.ndarray,
    radius: float,
    sensor_range: float,
    reach: float,
    visited: np.ndarray,
    active: np.ndarray,
    detected: np.ndarray,
    reached: np.ndarray,
    detected_by: np.ndarray,
    is_open: np.ndarray,
    dist: np.ndarray,
    target_dist: np.ndarray,
    nearest: np.ndarray,
    progress: np.ndarray,
    next_target_dist: np.ndarray,
    new_waypoints: np.ndarray,
    newly: np.ndarray,
    new_detections: np.ndarray,
) -> tuple[bool, bool, int, bool, bool]:  # pragma: no cover - compiled
    """Patrol's task update after a physics step, the steps of ``PatrolEnv._update_task`` in their order in
    one compiled call: :func:`patrol_targets_kernel` against the targets open before the step (``is_open``:
    ``nearest``, and ``progress = target_dist - nearest``), the predators inside a robot's sensor range
    (``detect_kernel``: ``newly``, ``new_detections`` per robot, added to ``detected_by``; none without an
    active predator), those within ``reach`` of an animal (``reached_kernel``), then the targets open now
    (:func:`open_targets_kernel`: ``is_open``, ``next_target_dist``).

    :return: whether a target was open before the step (else ``nearest`` and ``progress`` are left alone),
        whether one is open now (else ``next_target_dist`` is), how many predators were detected, whether
        a predator reached the herd (failure) and whether every waypoint is visited and every predator
        detected
    """
    was_open = patrol_targets_kernel(
        robot_pos, waypoints, predator_pos, is_open, radius, visited, dist, nearest, new_waypoints
    )
    if was_open:
        for i in range(nearest.shape[0]):
            progress[i] = target_dist[i] - nearest[i]
    any_active = False
    for k in range(active.shape[0]):
        any_active = any_active or active[k]
    n_detected = 0
    if any_active:
        n_detected = detect_kernel(
            robot_pos, predator_pos, sensor_range, active, detected, newly, new_detections
        )
        # the detected predators are inactive now: where the caller parks them does not matter here
        reached_kernel(predator_pos, cattle_pos, active, reach, reached)
    else:
        new_detections[:] = 0.0
    for i in range(detected_by.shape[0]):
        detected_by[i] += new_detections[i]
    failed, all_done = False, True
    for k in range(reached.shape[0]):
        failed = failed or reached[k]
        all_done = all_done and detected[k]
    for j in range(visited.shape[0]):
        all_done = all_done and visited[j]
    now_open = open_targets_kernel(dist, visited, active, is_open, next_target_dist)
    return was_open, now_open, n_detected, failed, all_done


@njit(cache=True)
def relative_slots_kernel(
    points: np.ndarray,
    robot_pos: np.ndarray,
    flag: np.ndarray,
    scale_by_flag: bool,
    size: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Observation slots ``out[i, j] = [(points_j - r_i) / size (times flag_j if scale_by_flag), flag_j]``,
    ``out`` ``(n_robots, n_points, 3)`` (patrol's waypoint and predator blocks)."""
    for i in range(robot_pos.shape[0]):
        for j in range(points.shape[0]):
            on = 1.0 if flag[j] else 0.0
            if scale_by_flag:  # numpy: relative * (flag / size)
                factor = on / size
                out[i, j, 0] = (points[j, 0] - robot_pos[i, 0]) * factor
                out[i, j, 1] = (points[j, 1] - robot_pos[i, 1]) * factor
            else:
                out[i, j, 0] = (points[j, 0] - robot_pos[i, 0]) / size
                out[i, j, 1] = (points[j, 1] - robot_pos[i, 1]) / size
            out[i, j, 2] = on
