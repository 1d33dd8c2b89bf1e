"""The interception task as the pasture runs it: the designated area, the starting scene, the break-aways,
the turn-backs, success and failure, and what the episode measured.

:class:`InterceptionTask` fills the task hooks of :class:`~sb3_ranch.envs.core.scenario.ScenarioHooks`;
:class:`~sb3_ranch.envs.interception.env.InterceptionEnv` (``env.py``, the scenario's documentation) adds
what the robots observe and earn on top of it.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from sb3_ranch._validation import check_bool
from sb3_ranch.envs.core.base import RanchParallelEnv
from sb3_ranch.envs.core.config import InterceptionRewardConfig, check_int, check_range
from sb3_ranch.envs.core.herd import herd_disc
from sb3_ranch.envs.interception.kernels import outside_kernel, turn_back_kernel

GUARD_WEIGHT = (
    1.0  # the entity levels' shaped Phi: weight of the guard ring's cover against one loose runaway's
)
ROBOT_START_DISTANCE = 14.0  # the robots start side by side this far from the herd centre (m)


class InterceptionEvents(NamedTuple):
    """What one control step did, for the reward terms of the same step."""

    credit: np.ndarray  # (n_robots, n_runaways) bool: the robot turned that runaway back in this step
    loose_time: np.ndarray  # (n_runaways,) s the runaway had been loose when turned (0 otherwise)
    n_turned: int = 0  # runaways turned back in this step (0: credit is all False)


class InterceptionTask(RanchParallelEnv[InterceptionEvents]):
    """The task hooks of the interception scenario (module docs); the env is :class:`InterceptionEnv`."""

    def _configure_task(
        self,
        n_runaways: int,
        area_radius: float,
        breakaway_window: tuple[float, float],
        reward: InterceptionRewardConfig | None,
        guard_weight: float,
        guard_slots: bool,
    ) -> None:
        check_int("n_runaways", n_runaways, 1, 10)
        if n_runaways > self.n_cattle:  # a contradiction between two arguments: name both
            raise ValueError(f"n_runaways must be at most n_cattle={self.n_cattle}, got {n_runaways!r}")
        check_range("area_radius", area_radius, 15.0, 49.0)
        if not isinstance(breakaway_window, tuple | list | np.ndarray) or len(breakaway_window) != 2:
            raise ValueError(f"breakaway_window must be a pair (earliest, latest), got {breakaway_window!r}")
        check_range("breakaway_window[0]", breakaway_window[0], 0.0, 1e5)
        check_range("breakaway_window[1]", breakaway_window[1], breakaway_window[0], 1e5)
        if reward is not None and not isinstance(reward, InterceptionRewardConfig):
            raise ValueError(
                f"reward must be an InterceptionRewardConfig or None, got {type(reward).__name__}"
            )
        self.n_runaways, self.area_radius = n_runaways, area_radius
        self.breakaway_window = tuple(float(x) for x in breakaway_window)
        self.reward_config = reward or InterceptionRewardConfig()
        check_range("guard_weight", guard_weight, 0.0, 100.0)
        # like shaping_gamma it is kept (unused) under reward_mode="paper", whose rescoring env takes the
        # run's kwargs; at the hinted levels it could never act
        if guard_weight != GUARD_WEIGHT and not self.assignment_free:
            raise ValueError(
                "guard_weight weighs the guard ring in the shaped reward of role_hints='local' / 'none'; "
                f"got role_hints={self.role_hints!r}"
            )
        self.guard_weight = float(guard_weight)
        check_bool("guard_slots", guard_slots)
        if guard_slots and not self.assignment_free:  # the hinted levels have no entity slots to add to
            raise ValueError(f"guard_slots needs role_hints='local' or 'none', got {self.role_hints!r}")
        self.guard_slots = bool(guard_slots)
        self.task_obs_dim = 3 + 5 * n_runaways
        self.task_state_dim = 2 + 6 * n_runaways

    def _place_landmarks(self) -> None:
        self.area_centre = np.full(2, self.world.size / 2.0)

    def _initial_positions(self) -> tuple[np.ndarray, np.ndarray]:
        rng = self.np_random
        herd_centre = self.area_centre + rng.uniform(-4.0, 4.0, 2)
        angle = rng.uniform(0, 2 * np.pi)
        outward = np.array([np.cos(angle), np.sin(angle)])
        across = np.array([-outward[1], outward[0]])
        offsets = (np.arange(self.n_robots) - (self.n_robots - 1) / 2.0)[:, None] * 2.0 * across
        robots = herd_centre + ROBOT_START_DISTANCE * outward + offsets
        return robots, herd_disc(self.np_random, self.n_cattle, herd_centre)

    def _reset_task(self) -> None:
        r = self.n_runaways
        self.break_time = np.sort(self.np_random.uniform(*self.breakaway_window, r))
        angle = self.np_random.uniform(0, 2 * np.pi, r)
        self.escape_dir = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        self.runaway_animal = np.full(r, -1, dtype=np.int64)
        self.loose = np.zeros(r, dtype=bool)
        self.turned = np.zeros(r, dtype=bool)
        self.escaped = np.zeros(self.n_cattle, dtype=bool)
        self._nothing_turned = InterceptionEvents(np.zeros((self.n_robots, r), dtype=bool), np.zeros(r))
        self._next_break = 0
        self._update_runaway_mask()

    def _start_breakaways(self) -> None:
        """Runaways whose time has come pick the animal at the herd's edge toward their escape direction."""
        if self._next_break >= self.n_runaways or self.break_time[self._next_break] > self.time:
            return
        due = (self.runaway_animal < 0) & (self.break_time <= self.time)
        pos = self.pasture.cattle_pos
        for r in np.flatnonzero(due):
            reach = (pos - self.herd_centre) @ self.escape_dir[r]
            reach[self.runaway_animal[self.runaway_animal >= 0]] = -np.inf
            self.runaway_animal[r] = int(np.argmax(reach))
            self.loose[r] = True
            self._next_break += 1
        self._update_runaway_mask()

    def _update_runaway_mask(self) -> None:
        """The herd model's runaway mask and escape directions (rebuilt only when ``loose`` changes)."""
        self._runaway_mask = np.zeros(self.n_cattle, dtype=bool)
        self._runaway_dir = np.zeros((self.n_cattle, 2))
        idx = self.runaway_animal[self.loose]
        self._runaway_mask[idx] = True
        self._runaway_dir[idx] = self.escape_dir[self.loose]

    def _runaways(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        self._start_breakaways()
        return self._runaway_mask, self._runaway_dir

    def _update_task(self) -> InterceptionEvents:
        p = self.pasture
        events = self._nothing_turned
        if np.count_nonzero(self.loose):  # a robot ahead of a loose runaway's shoulder turns it back
            credit = np.empty((self.n_robots, self.n_runaways), dtype=bool)
            loose_time = np.empty(self.n_runaways)
            n_turned = turn_back_kernel(
                self.herd.robot_ahead, self.runaway_animal, self.loose, self.time, self.break_time,
                self.turned, credit, loose_time,
            )  # fmt: skip
            events = InterceptionEvents(credit, loose_time, n_turned)
            if n_turned:
                self._update_runaway_mask()
        outside_kernel(p.cattle_pos, self.area_centre, self.area_radius, self.escaped)
        self.failed = bool(np.count_nonzero(self.escaped))
        self.succeeded = bool(not self.failed and np.count_nonzero(self.turned) == len(self.turned))
        return events

    def _task_state(self) -> np.ndarray:
        half, p = self.world.size / 2.0, self.pasture
        broken = (self.runaway_animal >= 0)[:, None]
        runaways = np.where(broken, (p.cattle_pos[np.maximum(self.runaway_animal, 0)] - half) / half, 0.0)
        flags = np.concatenate([self.loose, self.turned]).astype(np.float64)
        return np.concatenate(
            [(self.area_centre - half) / half, runaways.ravel(), self.escape_dir.ravel(), flags]
        )

    def _task_metrics(self) -> dict[str, Any]:
        return {
            "animals_escaped": int(self.escaped.sum()),
            "runaways_turned": int(self.turned.sum()),
            "runaways_total": int(self.n_runaways),
        }

    def _task_load(self) -> float:
        return self.n_runaways

    def _render_targets(self) -> list[tuple]:
        out: list[tuple] = [("circle", self.area_centre, self.area_radius, (200, 60, 60), 2)]
        pos = self.pasture.cattle_pos
        for r in np.flatnonzero(self.runaway_animal >= 0):
            colour = (220, 40, 40) if self.loose[r] else (60, 160, 60)
            out.append(("circle", pos[self.runaway_animal[r]], 1.6, colour, 2))
        return out
