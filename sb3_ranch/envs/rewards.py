"""Reward terms of the paper's eqs. (8) patrol, (9) interception and (10) herding, one function per term.

Every function is vectorised over robots: it returns an array ``(n_robots,)`` (terms shared by the team
are broadcast). Signs are applied here, so an env's reward is the plain sum of its terms. The definitions of
the symbols the paper leaves open are in ``docs/environments.md``.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.kernels import inverse_square_sum_kernel, mean_pairwise_cosine_kernel


def mean_pairwise_cosine(vectors: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """For every row ``i``: the mean over ``j != i`` of ``cos(v_i, v_j)`` (0 for zero vectors or one row).

    :param vectors: ``(n, 2)``
    :return: ``(n,)``
    """
    return mean_pairwise_cosine_kernel(np.ascontiguousarray(vectors, dtype=np.float64), eps)


# ----------------------------------------------------------------------------------------- eq. (8) patrol
def coverage_term(new_area: np.ndarray, total_area: float, alpha: float) -> np.ndarray:
    """``alpha_i * S_cover,i(t) / S_total``, eq. (8): share of the target area newly reached by robot i."""
    return alpha * np.asarray(new_area, dtype=np.float64) / total_area


def herd_closeness_term(dist_to_herd: np.ndarray, b_max: float, delta: float) -> np.ndarray:
    """``delta * (1 - b_i,cattle(t) / b_max)``, eq. (8), with the distance clipped to ``b_max``."""
    return delta * (1.0 - np.minimum(np.asarray(dist_to_herd, dtype=np.float64), b_max) / b_max)


def collision_term(collisions: np.ndarray, psi: float) -> np.ndarray:
    """``psi * coll(i, t)``, eq. (8): ``psi < 0`` penalises every contact robot i started this step."""
    return psi * np.asarray(collisions, dtype=np.float64)


def predator_detection_term(detected: np.ndarray, kappa: float) -> np.ndarray:
    """``kappa * jc(i, t)``, eq. (8): predators robot i detected this step."""
    return kappa * np.asarray(detected, dtype=np.float64)


def unnecessary_movement(step_length: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """``U(i, t)``: metres moved this step that did not bring robot i closer to its nearest open target.

    ``U = step_length - progress`` (progress = decrease of the distance to the nearest unvisited waypoint or
    undetected predator), in ``[0, 2 * step_length]``.
    """
    return np.maximum(np.asarray(step_length) - np.asarray(progress), 0.0)


def unnecessary_movement_term(amount: np.ndarray, tau: float) -> np.ndarray:
    """``-tau * U(i, t)``, eq. (8)."""
    return -tau * np.asarray(amount, dtype=np.float64)


# ----------------------------------------------------------------------------------- eq. (9) interception
def decayed_distance_term(distance: np.ndarray, tj: float, decay: float) -> np.ndarray:
    """``TJ * JL^decay = TJ * exp(-c * d_ijl)``, eq. (9): d_ijl = robot i to its interception point (m)."""
    return tj * np.exp(-decay * np.asarray(distance, dtype=np.float64))


def interception_term(credit: np.ndarray, loose_time: np.ndarray, kj: float, cs: float) -> np.ndarray:
    """``KJ * 1 / (WX + CS)``, eq. (9), summed over the runaways robot i turned back this step.

    :param credit: ``(n_robots, n_runaways)`` bool, robot i turned runaway r back this step
    :param loose_time: ``(n_runaways,)`` WX: seconds the runaway had been loose when it was turned
    """
    return kj * (np.asarray(credit, dtype=np.float64) @ (1.0 / (np.asarray(loose_time) + cs)))


def action_smoothness_term(action: np.ndarray, prev_action: np.ndarray, px: float) -> np.ndarray:
    """``-PX * ||a_t - a_{t-1}||^2``, eq. (9): actions as velocity commands in units of top speed."""
    return -px * np.sum((np.asarray(action) - np.asarray(prev_action)) ** 2, axis=-1)


def action_cooperation_term(actions: np.ndarray, nu: float) -> np.ndarray:
    """``nu * sum_{j != i} cos(a_i, a_j)``, eq. (9), as a mean over the other robots."""
    return nu * mean_pairwise_cosine(actions)


def proximity_term(robot_pos: np.ndarray, cattle_pos: np.ndarray, bm: float, beta: float) -> np.ndarray:
    """``-BM * sum_j 1 / (o_ij + beta)^2``, eq. (9): o_ij = distance from robot i to animal j (m)."""
    robots, cattle = (np.ascontiguousarray(x, dtype=np.float64) for x in (robot_pos, cattle_pos))
    return -bm * inverse_square_sum_kernel(robots, cattle, float(beta))


def completion_term(n_robots: int, success: bool, wc: float) -> np.ndarray:
    """``WC * 1``, eq. (9): paid to every robot on the step the task succeeds."""
    return np.full(n_robots, wc if success else 0.0)


# ---------------------------------------------------------------------------------------- eq. (10) herding
def target_proximity_term(dist_to_target: float, d_max: float, j_qg: float, n_robots: int) -> np.ndarray:
    """``J_QG * cos(pi * d_cent_to_target / (2 * d_qg_max))``, eq. (10), distance clipped to d_qg_max."""
    return np.full(n_robots, j_qg * np.cos(np.pi * min(dist_to_target, d_max) / (2.0 * d_max)))


def herd_density_term(dist_to_centroid: np.ndarray, scale: float, jm: float, n_robots: int) -> np.ndarray:
    """``JM_qg * (1 - tanh(var(d_cattle_to_centroid) / scale))``, eq. (10); ``scale`` in m^2."""
    d = np.asarray(dist_to_centroid, dtype=np.float64)
    variance = float(d @ d) / len(d) - (float(d.sum()) / len(d)) ** 2
    return np.full(n_robots, jm * (1.0 - np.tanh(max(variance, 0.0) / scale)))


def pressure_term(pressure: np.ndarray, avg_speed: np.ndarray, yp: float, beta: float) -> np.ndarray:
    """``-YP_qg * log(S(t) / (v_avg + beta))``, eq. (10), taken as ``log(1 + S / (v_avg + beta))`` >= 0.

    :param pressure: ``(n_robots,)`` S(t), the oppression index of robot i (sum of its flight-zone depths)
    :param avg_speed: ``(n_robots,)`` v_avg, robot i's mean speed so far (m/s)
    """
    return -yp * np.log1p(np.asarray(pressure) / (np.asarray(avg_speed) + beta))


def path_term(path_deviation: np.ndarray, max_travel: float, coef: float) -> np.ndarray:
    """``beta * exp(-path_opti / zd_jl)``, eq. (10): path_opti = path length - straight displacement (m)."""
    return coef * np.exp(-np.asarray(path_deviation, dtype=np.float64) / max_travel)


def velocity_cooperation_term(velocities: np.ndarray, h_qg: float) -> np.ndarray:
    """``h_qg * |sum_{j != i} cos(v_i, v_j)|``, eq. (10), as a mean over the other robots."""
    return h_qg * np.abs(mean_pairwise_cosine(velocities))


def speed_smoothness_term(speed_std: np.ndarray, sd_max: float, aq: float) -> np.ndarray:
    """``AQ_qg * (1 - delta_speed / SD_max)``, eq. (10): delta_speed = std of robot i's recent speed."""
    return aq * (1.0 - np.asarray(speed_std, dtype=np.float64) / sd_max)


def time_bonus_term(n_robots: int, success: bool, t_act: float, t_max: float, w_qg: float) -> np.ndarray:
    """``W_qg * (T_max - T_act) / T_max``, eq. (10): paid to every robot on the step the herd is penned."""
    return np.full(n_robots, w_qg * (t_max - t_act) / t_max if success else 0.0)
