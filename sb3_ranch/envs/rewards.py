"""Reward terms of the paper's eqs. (8) patrol, (9) interception and (10) herding, one function per term.

Every function is vectorised over robots: it returns an array ``(n_robots,)`` (terms shared by the team
are broadcast). Signs are applied here, so an env's reward is the plain sum of its terms. The definitions of
the symbols the paper leaves open are in ``docs/environments.md``.

The terms that are plain arithmetic are compiled (numba ``njit``; arguments are numpy arrays and numbers),
and ``patrol_terms`` / ``interception_terms`` / ``herding_terms`` evaluate them for one env step in one
compiled call (one call instead of one numpy chain per term, ~1 us each). The terms with ``exp``, ``log``,
``cos`` or ``tanh`` stay numpy functions: numpy computes those with its own SIMD code on this CPU, whose last
bits a compiled loop would not repeat, and seeded episodes stay bit-identical
(``benchmarks/env_fingerprint.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_ranch.envs.kernels import inverse_square_sum_kernel, mean_pairwise_cosine_kernel
from sb3_ranch.envs.step_kernels import distances_to_point_kernel, recent_std_kernel

#: the row order of :func:`patrol_terms`, :func:`interception_terms` and :func:`herding_terms`
PATROL_TERMS = ("coverage", "herd_closeness", "collision", "predator_detected", "unnecessary_movement")
INTERCEPTION_TERMS = ("interception", "smoothness", "cooperation", "proximity", "completion")
HERDING_TERMS = ("cooperation", "speed_smoothness", "time_bonus")
#: vectors shorter than this have no direction (their cosine with any other is 0)
COSINE_EPS = 1e-9


def mean_pairwise_cosine(vectors: np.ndarray, eps: float = COSINE_EPS) -> np.ndarray:
    """For every row ``i``: the mean over ``j != i`` of ``cos(v_i, v_j)`` (0 for zero vectors or one row).

    :param vectors: ``(n, 2)``
    :return: ``(n,)``
    """
    return mean_pairwise_cosine_kernel(np.ascontiguousarray(vectors, dtype=np.float64), eps)


# ----------------------------------------------------------------------------------------- eq. (8) patrol
@njit(cache=True)
def coverage_term(new_area: np.ndarray, total_area: float, alpha: float) -> np.ndarray:
    """``alpha_i * S_cover,i(t) / S_total``, eq. (8): share of the target area newly reached by robot i."""
    return alpha * new_area / total_area


@njit(cache=True)
def herd_closeness_term(dist_to_herd: np.ndarray, b_max: float, delta: float) -> np.ndarray:
    """``delta * (1 - b_i,cattle(t) / b_max)``, eq. (8), with the distance clipped to ``b_max``."""
    return delta * (1.0 - np.minimum(dist_to_herd, b_max) / b_max)


@njit(cache=True)
def collision_term(collisions: np.ndarray, psi: float) -> np.ndarray:
    """``psi * coll(i, t)``, eq. (8): ``psi < 0`` penalises every contact robot i started this step."""
    return psi * collisions


@njit(cache=True)
def predator_detection_term(detected: np.ndarray, kappa: float) -> np.ndarray:
    """``kappa * jc(i, t)``, eq. (8): predators robot i detected this step."""
    return kappa * detected


@njit(cache=True)
def unnecessary_movement(step_length: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """``U(i, t)``: metres moved this step that did not bring robot i closer to its nearest open target.

    ``U = step_length - progress`` (progress = decrease of the distance to the nearest unvisited waypoint or
    undetected predator), in ``[0, 2 * step_length]``.
    """
    return np.maximum(step_length - progress, 0.0)


@njit(cache=True)
def unnecessary_movement_term(amount: np.ndarray, tau: float) -> np.ndarray:
    """``-tau * U(i, t)``, eq. (8)."""
    return -tau * amount


@njit(cache=True)
def patrol_terms(
    new_waypoints: np.ndarray,
    waypoint_area: float,
    robot_pos: np.ndarray,
    herd_centre: np.ndarray,
    collisions: np.ndarray,
    detected: np.ndarray,
    step_length: np.ndarray,
    progress: np.ndarray,
    n_waypoints: int,
    alpha: float,
    b_max: float,
    delta: float,
    psi: float,
    kappa: float,
    tau: float,
) -> np.ndarray:
    """Eq. (8)'s five terms of one step, rows in :data:`PATROL_TERMS` order: ``(5, n_robots)``.

    ``new_waypoints`` counts the waypoints robot i reached first this step (each covers ``waypoint_area``
    of the ``n_waypoints * waypoint_area`` target area); b_i,cattle is robot i's distance to
    ``herd_centre``.
    """
    dist_to_herd = distances_to_point_kernel(robot_pos, herd_centre)
    out = np.empty((5, robot_pos.shape[0]))
    out[0] = coverage_term(new_waypoints * waypoint_area, n_waypoints * waypoint_area, alpha)
    out[1] = herd_closeness_term(dist_to_herd, b_max, delta)
    out[2] = collision_term(collisions, psi)
    out[3] = predator_detection_term(detected, kappa)
    out[4] = unnecessary_movement_term(unnecessary_movement(step_length, progress), tau)
    return out


# ----------------------------------------------------------------------------------- eq. (9) interception
def decayed_distance_term(distance: np.ndarray, tj: float, decay: float) -> np.ndarray:
    """``TJ * JL^decay = TJ * exp(-c * d_ijl)``, eq. (9): d_ijl = robot i to its interception point (m)."""
    return tj * np.exp(-decay * np.asarray(distance, dtype=np.float64))


@njit(cache=True)
def interception_term(credit: np.ndarray, loose_time: np.ndarray, kj: float, cs: float) -> np.ndarray:
    """``KJ * 1 / (WX + CS)``, eq. (9), summed over the runaways robot i turned back this step.

    :param credit: ``(n_robots, n_runaways)`` bool, robot i turned runaway r back this step
    :param loose_time: ``(n_runaways,)`` WX: seconds the runaway had been loose when it was turned
    """
    weight = 1.0 / (loose_time + cs)
    out = np.zeros(credit.shape[0])
    for i in range(credit.shape[0]):
        for r in range(credit.shape[1]):  # the sum of the matrix-vector product, in its order
            if credit[i, r]:
                out[i] += weight[r]
    return kj * out


@njit(cache=True)
def action_smoothness_term(action: np.ndarray, prev_action: np.ndarray, px: float) -> np.ndarray:
    """``-PX * ||a_t - a_{t-1}||^2``, eq. (9): actions as velocity commands in units of top speed."""
    out = np.empty(action.shape[0])
    for i in range(action.shape[0]):
        out[i] = (action[i, 0] - prev_action[i, 0]) ** 2 + (action[i, 1] - prev_action[i, 1]) ** 2
    return -px * out


@njit(cache=True)
def action_cooperation_term(actions: np.ndarray, nu: float) -> np.ndarray:
    """``nu * sum_{j != i} cos(a_i, a_j)``, eq. (9), as a mean over the other robots."""
    return nu * mean_pairwise_cosine_kernel(actions, COSINE_EPS)


@njit(cache=True)
def proximity_term(robot_pos: np.ndarray, cattle_pos: np.ndarray, bm: float, beta: float) -> np.ndarray:
    """``-BM * sum_j 1 / (o_ij + beta)^2``, eq. (9): o_ij = distance from robot i to animal j (m)."""
    return -bm * inverse_square_sum_kernel(robot_pos, cattle_pos, beta)


@njit(cache=True)
def completion_term(n_robots: int, success: bool, wc: float) -> np.ndarray:
    """``WC * 1``, eq. (9): paid to every robot on the step the task succeeds."""
    return np.full(n_robots, wc if success else 0.0)


@njit(cache=True)
def interception_terms(
    credit: np.ndarray,
    loose_time: np.ndarray,
    action: np.ndarray,
    prev_action: np.ndarray,
    robot_pos: np.ndarray,
    cattle_pos: np.ndarray,
    success: bool,
    kj: float,
    cs: float,
    px: float,
    nu: float,
    bm: float,
    beta: float,
    wc: float,
) -> np.ndarray:
    """Eq. (9)'s terms of one step but the decayed distance (numpy's ``exp``), rows in
    :data:`INTERCEPTION_TERMS` order: ``(5, n_robots)``."""
    out = np.empty((5, robot_pos.shape[0]))
    out[0] = interception_term(credit, loose_time, kj, cs)
    out[1] = action_smoothness_term(action, prev_action, px)
    out[2] = action_cooperation_term(action, nu)
    out[3] = proximity_term(robot_pos, cattle_pos, bm, beta)
    out[4] = completion_term(robot_pos.shape[0], success, wc)
    return out


# ---------------------------------------------------------------------------------------- eq. (10) herding
def target_proximity_term(dist_to_target: float, d_max: float, j_qg: float, n_robots: int) -> np.ndarray:
    """``J_QG * cos(pi * d_cent_to_target / (2 * d_qg_max))``, eq. (10), distance clipped to d_qg_max."""
    return np.full(n_robots, j_qg * np.cos(np.pi * min(dist_to_target, d_max) / (2.0 * d_max)))


def herd_density_term(dist_to_centroid: np.ndarray, scale: float, jm: float, n_robots: int) -> np.ndarray:
    """``JM_qg * (1 - tanh(var(d_cattle_to_centroid) / scale))``, eq. (10); ``scale`` in m^2."""
    d = np.asarray(dist_to_centroid, dtype=np.float64)
    # np.add.reduce is d.sum() without its Python wrapper (the same pairwise sum)
    variance = float(d @ d) / len(d) - (float(np.add.reduce(d)) / len(d)) ** 2
    return np.full(n_robots, jm * (1.0 - np.tanh(max(variance, 0.0) / scale)))


def pressure_term(ratio: np.ndarray, yp: float) -> np.ndarray:
    """``-YP_qg * log(S(t) / (v_avg + beta))``, eq. (10), taken as ``-YP_qg * log(1 + ratio)`` (log1p >= 0).

    :param ratio: ``(n_robots,)`` ``S(t) / (v_avg + beta)`` (:func:`herding_terms` computes it): S(t) the
        oppression index of robot i (sum of its flight-zone depths), v_avg its mean speed so far (m/s)
    """
    return -yp * np.log1p(ratio)


def path_term(exponent: np.ndarray, coef: float) -> np.ndarray:
    """``beta * exp(-path_opti / zd_jl)``, eq. (10): path_opti = path length - straight displacement (m).

    :param exponent: ``(n_robots,)`` ``-path_opti / zd_jl`` (:func:`herding_terms` computes it)
    """
    return coef * np.exp(exponent)


@njit(cache=True)
def velocity_cooperation_term(velocities: np.ndarray, h_qg: float) -> np.ndarray:
    """``h_qg * |sum_{j != i} cos(v_i, v_j)|``, eq. (10), as a mean over the other robots."""
    return h_qg * np.abs(mean_pairwise_cosine_kernel(velocities, COSINE_EPS))


@njit(cache=True)
def speed_smoothness_term(speed_std: np.ndarray, sd_max: float, aq: float) -> np.ndarray:
    """``AQ_qg * (1 - delta_speed / SD_max)``, eq. (10): delta_speed = std of robot i's recent speed."""
    return aq * (1.0 - speed_std / sd_max)


@njit(cache=True)
def time_bonus_term(n_robots: int, success: bool, t_act: float, t_max: float, w_qg: float) -> np.ndarray:
    """``W_qg * (T_max - T_act) / T_max``, eq. (10): paid to every robot on the step the herd is penned."""
    return np.full(n_robots, w_qg * (t_max - t_act) / t_max if success else 0.0)


@njit(cache=True)
def herding_terms(
    robot_pos: np.ndarray,
    robot_vel: np.ndarray,
    start_pos: np.ndarray,
    path_length: np.ndarray,
    speed_history: np.ndarray,
    last_row: int,
    speed_window: int,
    cattle_pos: np.ndarray,
    herd_centre: np.ndarray,
    pen_centre: np.ndarray,
    pressure: np.ndarray,
    time: float,
    success: bool,
    t_max: float,
    sd_max: float,
    h_qg: float,
    aq: float,
    w_qg: float,
    beta: float,
    max_travel: float,
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """Eq. (10) for one step: the arithmetic terms, rows in :data:`HERDING_TERMS` order ``(3, n_robots)``,
    and the inputs of the four numpy terms.

    :param speed_history: ring buffer of robot speeds, ``last_row`` this step's row; delta_speed is the std
        of the last ``speed_window`` rows
    :param pressure: S(t) of every robot ``(n_robots,)``
    :param beta: the pressure term's ``beta``; ``max_travel``: the path term's ``zd_jl`` (m)
    :return: ``(terms, d_cattle_to_centroid, d_cent_to_target, S / (v_avg + beta), -path_opti / zd_jl)``
        with v_avg = path length / time and path_opti = path length - straight displacement
    """
    m = robot_pos.shape[0]
    to_centroid = distances_to_point_kernel(cattle_pos, herd_centre)
    to_pen = np.hypot(herd_centre[0] - pen_centre[0], herd_centre[1] - pen_centre[1])
    ratio, exponent = np.empty(m), np.empty(m)
    for i in range(m):
        avg_speed = path_length[i] / max(time, 1e-9)
        ratio[i] = pressure[i] / (avg_speed + beta)
        straight = np.hypot(robot_pos[i, 0] - start_pos[i, 0], robot_pos[i, 1] - start_pos[i, 1])
        exponent[i] = -(path_length[i] - straight) / max_travel
    speed_std = np.empty(m)
    recent_std_kernel(speed_history, last_row, speed_window, speed_std)
    out = np.empty((3, m))
    out[0] = velocity_cooperation_term(robot_vel, h_qg)
    out[1] = speed_smoothness_term(speed_std, sd_max, aq)
    out[2] = time_bonus_term(m, success, time, t_max, w_qg)
    return out, to_centroid, to_pen, ratio, exponent
