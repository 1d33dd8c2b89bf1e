"""How well the team covers its targets, without assigning targets to robots.

- :func:`cover_cost`: the mean over targets of the nearest robot's distance (capped and scaled to [0, 1]),
  the landmark term of mpe2's ``simple_spread``; the assignment-free shaping potentials of
  ``role_hints="local"`` / ``"none"`` are built from it.
- :func:`marginal_cover`: each robot's share of that cover, ``cover_cost`` without the robot minus
  ``cover_cost`` with it (the difference reward of Wolpert and Tumer 2002, as a potential: Devlin et al.
  2014), the per-robot potentials of ``reward_mode="difference"``.
- :func:`heading_targets` and :class:`CoordinationTally`: the coordination metric. At each decision a
  moving robot *heads for* the open target whose direction is closest to its displacement (within
  ``HEADING_COS``); the decision's score is the number of distinct targets headed for over the most there
  could be, ``min(robots heading somewhere, open targets)``. Decisions with fewer than two of either are
  not scored (nothing to coordinate). The episode's ``distinct_targets`` is the mean score: 1 when robots
  that head somewhere always head for different targets, lower the more they duplicate. Random motion
  rarely duplicates, so ``heading_to_targets`` (the share of robot decisions that head for an open target)
  goes with it: coordination is a high ``distinct_targets`` at a high ``heading_to_targets``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_ranch.envs.core.sums import numpy_sum

#: a robot heads for a target if the cosine between its displacement and the target direction is above this
HEADING_COS = 0.8
#: displacements shorter than this over a decision are no motion (m)
MIN_DISPLACEMENT = 0.05


def cover_cost(robot_pos: np.ndarray, points: np.ndarray, is_open: np.ndarray, cap: float) -> float:
    """``sum over open points of min(min_i |robot_i - point|, cap) / cap``, divided by the number of points
    (open or not): 0 when a robot stands on every open point, at most 1.

    :param robot_pos: ``(n_robots, 2)`` (m)
    :param points: ``(n_points, 2)`` target points (m); ``n_points >= 1``
    :param is_open: ``(n_points,)`` bool: the point still needs a robot
    :param cap: distance (m) beyond which a point counts as uncovered (> 0)
    """
    return cover_cost_kernel(robot_pos, points, is_open, cap)


@njit(cache=True)
def cover_cost_kernel(
    robot_pos: np.ndarray, points: np.ndarray, is_open: np.ndarray, cap: float
) -> float:  # pragma: no cover - compiled
    """:func:`cover_cost` in one compiled call: the numpy expression ``np.minimum(np.hypot(robot_pos[:,
    None] - points[is_open]).min(axis=0), cap).sum() / (cap * len(points))`` with the same ``hypot`` and
    numpy's summation order (``core/sums.py``)."""
    capped = np.empty(points.shape[0])
    n_open = 0
    for q in range(points.shape[0]):
        if is_open[q]:
            nearest = np.inf
            for i in range(robot_pos.shape[0]):
                nearest = min(
                    nearest, np.hypot(robot_pos[i, 0] - points[q, 0], robot_pos[i, 1] - points[q, 1])
                )
            capped[n_open] = min(nearest, cap)
            n_open += 1
    if not n_open:
        return 0.0
    return numpy_sum(capped[:n_open]) / (cap * points.shape[0])


def marginal_cover(robot_pos: np.ndarray, points: np.ndarray, is_open: np.ndarray, cap: float) -> np.ndarray:
    """``(n_robots,)``: ``cover_cost`` of the team without robot i minus ``cover_cost`` of the whole team,
    in [0, 1]. Only the nearest robot of an open point matters for it, so robot i earns, for each open point
    it is the single nearest robot to, ``min(second nearest distance, cap) - min(its distance, cap)`` (the
    second distance ``cap`` when it is the only robot), / ``(cap * n_points)``; a tie for nearest earns 0.
    The arguments are those of :func:`cover_cost`.
    """
    return marginal_cover_kernel(robot_pos, points, is_open, cap)


@njit(cache=True)
def marginal_cover_kernel(
    robot_pos: np.ndarray, points: np.ndarray, is_open: np.ndarray, cap: float
) -> np.ndarray:  # pragma: no cover - compiled
    """:func:`marginal_cover` in one compiled call."""
    out = np.zeros(robot_pos.shape[0])
    if not points.shape[0]:  # no target: no share (cover_cost is 0 then too)
        return out
    for q in range(points.shape[0]):
        if not is_open[q]:
            continue
        nearest, second, owner = np.inf, np.inf, -1
        for i in range(robot_pos.shape[0]):
            d = np.hypot(robot_pos[i, 0] - points[q, 0], robot_pos[i, 1] - points[q, 1])
            if d < nearest:
                nearest, second, owner = d, nearest, i
            elif d < second:
                second = d
        out[owner] += min(second, cap) - min(nearest, cap)
    return out / (cap * points.shape[0])


def heading_targets(
    start: np.ndarray, end: np.ndarray, points: np.ndarray, is_open: np.ndarray
) -> np.ndarray:
    """``(n_robots,)``: the index of the open target each robot heads for over a decision, -1 for none.

    :param start: ``(n_robots, 2)`` positions at the decision (m)
    :param end: ``(n_robots, 2)`` positions after it (m)
    :param points: ``(n_points, 2)`` target points at the decision (m)
    :param is_open: ``(n_points,)`` bool
    """
    out = np.full(len(start), -1)
    if not len(points) or not np.count_nonzero(is_open):
        return out
    motion = end - start
    to_target = points[None, :, :] - start[:, None, :]
    # numpy's matmul dots through BLAS, whose rounding a compiled loop would not repeat: kept in numpy
    dots = (to_target @ motion[:, :, None])[..., 0]
    heading_choice_kernel(motion, to_target, dots, is_open, out)
    return out


@njit(cache=True)
def heading_choice_kernel(
    motion: np.ndarray, to_target: np.ndarray, dots: np.ndarray, is_open: np.ndarray, out: np.ndarray
) -> None:  # pragma: no cover - compiled
    """The rest of :func:`heading_targets` per robot ``i``: the cosines ``dots[i] / (max(|to_target[i]|,
    1e-9) * max(|motion[i]|, 1e-9))`` over the open targets (``np.hypot``, numpy's order of products), the
    first largest (``argmax``), kept in ``out[i]`` if the robot moved ``MIN_DISPLACEMENT`` and the cosine
    reaches ``HEADING_COS``."""
    for i in range(motion.shape[0]):
        moved = np.hypot(motion[i, 0], motion[i, 1])
        scale = max(moved, 1e-9)
        best, best_cosine = 0, -np.inf
        for q in range(to_target.shape[1]):
            if not is_open[q]:
                continue
            reach = max(np.hypot(to_target[i, q, 0], to_target[i, q, 1]), 1e-9)
            cosine = dots[i, q] / (reach * scale)
            if cosine > best_cosine:
                best, best_cosine = q, cosine
        if moved >= MIN_DISPLACEMENT and best_cosine >= HEADING_COS:
            out[i] = best


def distinct_share(heading: np.ndarray, n_open: int) -> float | None:
    """One decision's score: distinct targets headed for / ``min(robots heading, n_open)``; ``None`` when
    that minimum is below 2."""
    targets = heading[heading >= 0]
    most = min(len(targets), n_open)
    if most < 2:
        return None
    return len(set(targets.tolist())) / most  # = len(np.unique(targets)), without its sort


class CoordinationTally:
    """The episode's scored decisions (module docs), and how often robots head for any open target."""

    def __init__(self) -> None:
        self.total, self.count = 0.0, 0
        self.heading, self.robot_decisions = 0, 0

    def add(self, start: np.ndarray, end: np.ndarray, points: np.ndarray, is_open: np.ndarray) -> None:
        """Score one decision (skipped if it has nothing to coordinate)."""
        n_open = int(np.count_nonzero(is_open))
        heading = heading_targets(start, end, points, is_open)
        if n_open:
            self.heading += int(np.count_nonzero(heading >= 0))
            self.robot_decisions += len(heading)
        score = distinct_share(heading, n_open)
        if score is not None:
            self.total += score
            self.count += 1

    def metrics(self) -> dict[str, float]:
        """``distinct_targets`` (the mean score) and ``heading_to_targets`` (the share of robot decisions,
        while a target is open, that head for one: low for random motion, which also splits up by chance),
        each left out while it has nothing to average."""
        out = {"distinct_targets": self.total / self.count} if self.count else {}
        if self.robot_decisions:
            out["heading_to_targets"] = self.heading / self.robot_decisions
        return out
