"""Compiled (numba) bookkeeping of the env step: robot motion, predators, patrol targets.

Each kernel replaces a chain of numpy calls on ``(n_robots, 2)``-sized arrays (about 1 us per call, most of
the cost of a ranch step besides the physics) with one compiled call. They repeat the numpy code's
arithmetic operation by operation (``np.hypot`` for lengths, the same order of products and sums, no
reductions that numpy would pair differently), so seeded episodes stay bit-identical
(``benchmarks/env_fingerprint.py``). Functions numpy evaluates with its own SIMD code (``arctan2``, ``exp``,
``log``, ``cos``) are left to numpy by the callers.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def robot_velocity_kernel(
    command: np.ndarray, vel: np.ndarray, max_speed: float, max_change: float, out: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Robot velocities after one control step: each robot follows its command (units of top speed)
    within ``max_change`` = acceleration limit x dt (m/s); written into ``out`` ``(n_robots, 2)``."""
    for i in range(vel.shape[0]):
        dx = command[i, 0] * max_speed - vel[i, 0]
        dy = command[i, 1] * max_speed - vel[i, 1]
        scale = min(1.0, max_change / max(np.hypot(dx, dy), 1e-9))
        out[i, 0] = vel[i, 0] + dx * scale
        out[i, 1] = vel[i, 1] + dy * scale


@njit(cache=True)
def robot_bookkeeping_kernel(
    prev_pos: np.ndarray,
    pos: np.ndarray,
    vel: np.ndarray,
    heading: np.ndarray,
    step_collisions: np.ndarray,
    min_speed: float,
    path_length: np.ndarray,
    collisions: np.ndarray,
    speed_row: np.ndarray,
    last_heading: np.ndarray,
    has_heading: np.ndarray,
    heading_change: np.ndarray,
    step_length: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """After a physics step: step lengths, path lengths, collision counts, speeds and the heading-change
    metric of every robot (``base.RanchParallelEnv._advance``). ``heading`` is ``arctan2(vy, vx)`` of the
    new velocities; ``speed_row`` is the speed-history row of this step. Updates the arrays in place."""
    two_pi = 2.0 * np.pi
    for i in range(pos.shape[0]):
        length = np.hypot(pos[i, 0] - prev_pos[i, 0], pos[i, 1] - prev_pos[i, 1])
        step_length[i] = length
        path_length[i] += length
        collisions[i] += step_collisions[i]
        speed = np.hypot(vel[i, 0], vel[i, 1])
        speed_row[i] = speed
        if speed > min_speed:
            if has_heading[i]:
                heading_change[i] += abs((heading[i] - last_heading[i] + np.pi) % two_pi - np.pi)
            last_heading[i] = heading[i]
            has_heading[i] = True


@njit(cache=True)
def predator_velocity_kernel(
    predator_pos: np.ndarray, cattle_pos: np.ndarray, active: np.ndarray, speed: float, out: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Every predator walks at ``speed`` toward its nearest animal (first of equals); inactive ones get a
    zero velocity. Written into ``out`` ``(n_predators, 2)``."""
    for k in range(predator_pos.shape[0]):
        best, best_d = 0, np.inf
        for j in range(cattle_pos.shape[0]):
            d = np.hypot(predator_pos[k, 0] - cattle_pos[j, 0], predator_pos[k, 1] - cattle_pos[j, 1])
            if d < best_d:
                best, best_d = j, d
        dx = cattle_pos[best, 0] - predator_pos[k, 0]
        dy = cattle_pos[best, 1] - predator_pos[k, 1]
        norm = max(np.hypot(dx, dy), 1e-9)
        on = 1.0 if active[k] else 0.0
        out[k, 0] = dx / norm * speed * on
        out[k, 1] = dy / norm * speed * on


@njit(cache=True)
def detect_kernel(
    robot_pos: np.ndarray,
    predator_pos: np.ndarray,
    sensor_range: float,
    active: np.ndarray,
    detected: np.ndarray,
    newly: np.ndarray,
    counts: np.ndarray,
) -> int:  # pragma: no cover - compiled
    """Active predators inside some robot's sensor range: ``counts[i]`` = how many robot ``i`` sees,
    ``newly[k]`` = predator ``k`` is seen; seen predators become detected and inactive. Returns how many."""
    n_new = 0
    counts[:] = 0.0
    for k in range(predator_pos.shape[0]):
        newly[k] = False
        if not active[k]:
            continue
        for i in range(robot_pos.shape[0]):
            if (
                np.hypot(robot_pos[i, 0] - predator_pos[k, 0], robot_pos[i, 1] - predator_pos[k, 1])
                <= sensor_range
            ):
                counts[i] += 1.0
                newly[k] = True
        if newly[k]:
            n_new += 1
            detected[k] = True
            active[k] = False
    return n_new


@njit(cache=True)
def reached_kernel(
    predator_pos: np.ndarray, cattle_pos: np.ndarray, active: np.ndarray, reach: float, reached: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Flag (in ``reached``) every active predator within ``reach`` of some animal."""
    for k in range(predator_pos.shape[0]):
        if not active[k]:
            continue
        for j in range(cattle_pos.shape[0]):
            if (
                np.hypot(predator_pos[k, 0] - cattle_pos[j, 0], predator_pos[k, 1] - cattle_pos[j, 1])
                <= reach
            ):
                reached[k] = True
                break


@njit(cache=True)
def distances_to_point_kernel(points: np.ndarray, point: np.ndarray) -> np.ndarray:  # pragma: no cover
    """``|points_i - point|`` (``np.hypot``) for points ``(n, 2)`` and one point ``(2,)``: ``(n,)``."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        out[i] = np.hypot(points[i, 0] - point[0], points[i, 1] - point[1])
    return out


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
def outside_kernel(
    pos: np.ndarray, centre: np.ndarray, radius: float, outside: np.ndarray
) -> None:  # pragma: no cover
    """Set ``outside[j]`` for every point farther than ``radius`` from ``centre`` (the others stay)."""
    for j in range(pos.shape[0]):
        if np.hypot(pos[j, 0] - centre[0], pos[j, 1] - centre[1]) > radius:
            outside[j] = True


@njit(cache=True)
def box_distance_kernel(
    pos: np.ndarray, low: np.ndarray, high: np.ndarray, out: np.ndarray
) -> int:  # pragma: no cover - compiled
    """``out[j]``: distance of point ``j`` to the box ``[low, high]`` (0 inside); returns how many points lie
    inside (borders included)."""
    inside = 0
    for j in range(pos.shape[0]):
        ex = low[0] - pos[j, 0]
        ex = ex if ex >= pos[j, 0] - high[0] else pos[j, 0] - high[0]
        ey = low[1] - pos[j, 1]
        ey = ey if ey >= pos[j, 1] - high[1] else pos[j, 1] - high[1]
        out[j] = np.hypot(ex if ex >= 0.0 else 0.0, ey if ey >= 0.0 else 0.0)
        if low[0] <= pos[j, 0] <= high[0] and low[1] <= pos[j, 1] <= high[1]:
            inside += 1
    return inside


@njit(cache=True)
def recent_std_kernel(
    history: np.ndarray, last_row: int, window: int, out: np.ndarray
) -> None:  # pragma: no cover
    """Per column of the ring buffer ``history``: the standard deviation of its last ``window`` rows (rows
    ``last_row, last_row - 1, ...`` modulo its length) as ``sqrt(max(E[x^2] - E[x]^2, 0))``."""
    n_rows = history.shape[0]
    for j in range(history.shape[1]):
        total, squares = 0.0, 0.0
        for q in range(window):
            v = history[(last_row - q) % n_rows, j]
            total += v
            squares += v * v
        mean = total / window
        out[j] = np.sqrt(max(squares / window - mean * mean, 0.0))


@njit(cache=True)
def nearest_lead_point_kernel(
    robot_pos: np.ndarray,
    cattle_pos: np.ndarray,
    animal: np.ndarray,
    direction: np.ndarray,
    lead: float,
    loose: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Interception's ``d_ijl``: ``out[i]`` = distance of robot ``i`` to the nearest point ``lead`` metres
    ahead of a loose runaway (``cattle_pos[animal_r] + lead * direction_r``); at least one must be loose."""
    for i in range(robot_pos.shape[0]):
        best = np.inf
        for r in range(animal.shape[0]):
            if loose[r]:
                a = max(animal[r], 0)
                px = cattle_pos[a, 0] + lead * direction[r, 0]
                py = cattle_pos[a, 1] + lead * direction[r, 1]
                d = np.hypot(robot_pos[i, 0] - px, robot_pos[i, 1] - py)
                best = min(best, d)
        out[i] = best


@njit(cache=True)
def role_points_kernel(
    role_runaway: np.ndarray,
    role_guard: np.ndarray,
    cattle_pos: np.ndarray,
    animal: np.ndarray,
    direction: np.ndarray,
    lead: float,
    centre: np.ndarray,
    ring_offsets: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Interception's role targets: robot ``i`` chasing runaway ``r = role_runaway[i] >= 0`` gets the point
    ``lead`` metres ahead of it; a free robot its guard slot ``centre + ring_offsets[role_guard[i]]``."""
    for i in range(role_runaway.shape[0]):
        r = role_runaway[i]
        if r >= 0:
            a = max(animal[r], 0)
            out[i, 0] = cattle_pos[a, 0] + lead * direction[r, 0]
            out[i, 1] = cattle_pos[a, 1] + lead * direction[r, 1]
        else:
            out[i, 0] = centre[0] + ring_offsets[role_guard[i], 0]
            out[i, 1] = centre[1] + ring_offsets[role_guard[i], 1]


@njit(cache=True)
def turn_back_kernel(
    robot_ahead: np.ndarray,
    animal: np.ndarray,
    loose: np.ndarray,
    time: float,
    break_time: np.ndarray,
    turned: np.ndarray,
    credit: np.ndarray,
    loose_time: np.ndarray,
) -> int:  # pragma: no cover - compiled
    """Interception: ``credit[i, r]`` = robot ``i`` stands ahead of loose runaway ``r``'s shoulder (inside
    its flight zone), which turns the runaway back; ``loose_time[r]`` = seconds it had been loose if turned
    now, else 0. Turned runaways become ``turned`` and no longer ``loose``. Returns how many turned now."""
    n_turned = 0
    for r in range(animal.shape[0]):
        now = False
        for i in range(credit.shape[0]):
            credit[i, r] = robot_ahead[max(animal[r], 0), i] and loose[r]
            now = now or credit[i, r]
        loose_time[r] = time - break_time[r] if now else 0.0
        if now:
            n_turned += 1
            turned[r] = True
            loose[r] = False
    return n_turned
