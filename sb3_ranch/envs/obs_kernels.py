"""Compiled (numba) pieces of the observations: the scenario blocks, the role target, the final clip.

``kernels.observe_kernel`` writes the shared part of every robot's observation (its own state, the other
robots, the herd); these write the rest into the same ``(n_robots, dim)`` buffer, one call per block
instead of a chain of numpy expressions, with the numpy code's arithmetic operation by operation (the
fingerprints of ``benchmarks/env_fingerprint.py`` hold).
"""

from __future__ import annotations

import numpy as np
from numba import njit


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


@njit(cache=True)
def runaway_slots_kernel(
    cattle_pos: np.ndarray,
    animal: np.ndarray,
    robot_pos: np.ndarray,
    escape_dir: np.ndarray,
    loose: np.ndarray,
    size: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Interception's runaway slots: columns ``5 r .. 5 r + 4`` of ``out`` ``(n_robots, 5 n_runaways)`` are
    ``[(run_r - robot_i) * loose_r / size, escape_r * loose_r, loose_r]``, ``run_r = cattle_pos[max(a_r, 0)]``
    with ``a_r = animal[r]``."""
    for i in range(robot_pos.shape[0]):
        for r in range(animal.shape[0]):
            a, c = max(animal[r], 0), 5 * r
            on = 1.0 if loose[r] else 0.0
            factor = on / size
            out[i, c] = (cattle_pos[a, 0] - robot_pos[i, 0]) * factor
            out[i, c + 1] = (cattle_pos[a, 1] - robot_pos[i, 1]) * factor
            out[i, c + 2] = escape_dir[r, 0] * on
            out[i, c + 3] = escape_dir[r, 1] * on
            out[i, c + 4] = on


@njit(cache=True)
def target_obs_kernel(
    targets: np.ndarray, robot_pos: np.ndarray, size: float, out: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Role-target observation ``out[i, :3] = [rel_x, rel_y, sqrt(rel_x^2 + rel_y^2)]`` with ``rel = (target_i
    - robot_i) / size``; with 5 columns (``obs_role_direction``) also ``out[i, 3:5]`` = the unit vector
    ``(target_i - robot_i) / max(|target_i - robot_i|, 1e-6)`` (``(0, 0)`` on the target itself).
    ``targets`` ``(n_robots, 2)``, ``out`` ``(n_robots, 3)`` or ``(n_robots, 5)``."""
    for i in range(robot_pos.shape[0]):
        ox = targets[i, 0] - robot_pos[i, 0]
        oy = targets[i, 1] - robot_pos[i, 1]
        rx, ry = ox / size, oy / size
        out[i, 0], out[i, 1], out[i, 2] = rx, ry, np.sqrt(rx * rx + ry * ry)
        if out.shape[1] == 5:
            distance = max(np.sqrt(ox * ox + oy * oy), 1e-6)
            out[i, 3], out[i, 4] = ox / distance, oy / distance


@njit(cache=True)
def clip_obs_kernel(values: np.ndarray, obs: np.ndarray) -> None:  # pragma: no cover - compiled
    """``values`` clipped to at most 1 in place, then to at least -1 into the float32 ``obs``."""
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            v = values[i, j]
            if not v <= 1.0:  # np.minimum(v, 1.0): NaN stays NaN
                v = v if v != v else 1.0
            values[i, j] = v
            obs[i, j] = v if (v >= -1.0 or v != v) else -1.0


@njit(cache=True)
def area_obs_kernel(
    centre: np.ndarray, robot_pos: np.ndarray, size: float, radius: float, out: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Interception's area block ``out[i, :3] = [(centre - robot_i) / size, |robot_i - centre| / radius]``."""
    for i in range(robot_pos.shape[0]):
        out[i, 0] = (centre[0] - robot_pos[i, 0]) / size
        out[i, 1] = (centre[1] - robot_pos[i, 1]) / size
        out[i, 2] = np.hypot(robot_pos[i, 0] - centre[0], robot_pos[i, 1] - centre[1]) / radius


@njit(cache=True)
def pen_obs_kernel(
    pen_centre: np.ndarray,
    robot_pos: np.ndarray,
    herd_centre: np.ndarray,
    size: float,
    fraction: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Herding's block ``out[i] = [(pen - robot_i) / size, (pen - herd centre) / size, fraction in the pen]``,
    ``out`` ``(n_robots, 5)``."""
    to_pen_x, to_pen_y = (pen_centre[0] - herd_centre[0]) / size, (pen_centre[1] - herd_centre[1]) / size
    for i in range(robot_pos.shape[0]):
        out[i, 0] = (pen_centre[0] - robot_pos[i, 0]) / size
        out[i, 1] = (pen_centre[1] - robot_pos[i, 1]) / size
        out[i, 2], out[i, 3], out[i, 4] = to_pen_x, to_pen_y, fraction


@njit(cache=True)
def interception_obs_kernel(
    centre: np.ndarray,
    radius: float,
    cattle_pos: np.ndarray,
    animal: np.ndarray,
    escape_dir: np.ndarray,
    loose: np.ndarray,
    robot_pos: np.ndarray,
    size: float,
    out: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """Interception's block: the area (:func:`area_obs_kernel`) in ``out[:, :3]``, then the runaway slots
    (:func:`runaway_slots_kernel`), ``out`` ``(n_robots, 3 + 5 n_runaways)``."""
    area_obs_kernel(centre, robot_pos, size, radius, out)
    runaway_slots_kernel(cattle_pos, animal, robot_pos, escape_dir, loose, size, out[:, 3:])
