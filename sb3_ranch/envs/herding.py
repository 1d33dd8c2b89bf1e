# noqa: D212, D415
"""
# Ranch Herding

| Import             | `from sb3_ranch.envs import herding_v0`                  |
|--------------------|----------------------------------------------------------|
| Actions            | Discrete/Continuous                                      |
| Parallel API       | Yes (native `ParallelEnv`)                               |
| Manual Control     | No                                                       |
| Agents             | `agents= [robot_0, robot_1, robot_2]`                    |
| Agent Count        | 3 (1-10)                                                 |
| Action Shape       | (1) / (2)                                                |
| Action Values      | Discrete(9) / Box(-1.0, 1.0, (2,))                       |
| Observation Shape  | (43,) with the defaults                                  |
| Observation Values | [-1, 1]                                                  |

The robots drive the herd into a square pen (`pen_size` = 20 m) in a random corner of the pasture. The
herd starts in the middle region and only moves when a robot enters an animal's flight zone, so the
robots must collect stragglers and push the herd from behind (Stroembom's collect/drive).

**Success** (`terminated=True`, `is_success=True`): at least `pen_fraction` (90 %) of the herd inside the
pen. **Time limit**: `max_cycles` steps of 0.2 s (`truncated=True`, `is_success=False`); there is no
failure termination.

### Dynamics
As in `patrol`: pymunk circles, robots at most 2 m/s, the Stroembom-based herd model of `herd.py`.

### Reward (eq. (10), per robot i)
`QG(t) = J_QG * cos(pi * d_cent_to_target / (2 d_qg_max)) + JM_qg * (1 - tanh(var(d_cattle_to_centroid) /
scale)) - YP_qg * log(1 + S(t) / (v_avg + beta)) + beta_path * exp(-path_opti / zd_jl)
+ h_qg * |mean_j cos(v_i, v_j)| + AQ_qg * (1 - delta_speed / SD_max) + W_qg * (T_max - T_act) / T_max`
with S(t) the oppression index of robot i (sum over animals of how deep it stands in their flight zones,
each in [0, 1]), v_avg its mean speed so far, path_opti its path length minus its straight displacement,
delta_speed the std of its speed over the last 10 steps; the time bonus is paid on the success step.
`infos[agent]["reward_terms"]` has the seven terms.

### Observation (per robot, all in [-1, 1])
The shared part (see `patrol`), then: pen centre relative (2), herd centre to pen centre (2), fraction of
the herd inside the pen (1).

### Arguments

``` python
herding_v0.parallel_env(n_robots=3, n_cattle=20, max_cycles=500, continuous_actions=False,
                        render_mode=None, k_nearest=5, world=None, herd=None, predators=None,
                        pen_size=20.0, pen_fraction=0.9, reward=None)
```

`n_robots`, `n_cattle`, `max_cycles`, `continuous_actions`, `render_mode`, `k_nearest`, `world`, `herd`:
as in `patrol`. `predators` is accepted for a uniform signature; this scenario has no predators.

`pen_size`: side of the square pen (m), 5-50.

`pen_fraction`: share of the herd that must be inside the pen for success, (0, 1].

`reward`: a `HerdingRewardConfig` with the eq. (10) coefficients.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sb3_ranch.envs import rewards
from sb3_ranch.envs.base import SPEED_HISTORY, RanchParallelEnv
from sb3_ranch.envs.config import HerdingRewardConfig, check_range
from sb3_ranch.envs.herd import length, unit
from sb3_ranch.envs.roles import greedy_assignment


# reward_mode="shaped" (docs/environments.md, "Shaped rewards")
DRIVE_SPACING = 5.0  # lateral distance between the drive points behind the herd (m)
DRIVE_BEHIND = 4.5  # drive points lie this far behind the herd's rear edge (m)
HERD_SHAPING = 5.0  # Phi_i = HERD_SHAPING * (1 - d_herd_pen / size) + ROLE_SHAPING * (1 - d_i / size)
ROLE_SHAPING = 1.0
SUCCESS_BONUS = 5.0


class HerdingEnv(RanchParallelEnv):
    metadata = {**RanchParallelEnv.metadata, "name": "herding_v0"}

    def __init__(
        self,
        n_robots: int = 3,
        n_cattle: int = 20,
        max_cycles: int = 500,
        continuous_actions: bool = False,
        render_mode: str | None = None,
        k_nearest: int = 5,
        world: Any = None,
        herd: Any = None,
        predators: Any = None,
        decision_interval: int = 1,
        obs_agent_id: bool = False,
        obs_role_target: bool = False,
        reward_mode: str = "paper",
        shaping_gamma: float = 0.99,
        pen_size: float = 20.0,
        pen_fraction: float = 0.9,
        reward: HerdingRewardConfig | None = None,
    ) -> None:
        super().__init__(
            n_robots,
            n_cattle,
            max_cycles,
            continuous_actions,
            render_mode,
            k_nearest,
            world,
            herd,
            predators,
            decision_interval=decision_interval,
            obs_agent_id=obs_agent_id,
            obs_role_target=obs_role_target,
            reward_mode=reward_mode,
            shaping_gamma=shaping_gamma,
            pen_size=pen_size,
            pen_fraction=pen_fraction,
            reward=reward,
        )

    def _configure_task(self, pen_size: float, pen_fraction: float, reward: Any) -> None:
        check_range("pen_size", pen_size, 5.0, 50.0)
        check_range("pen_fraction", pen_fraction, 1e-6, 1.0)
        if reward is not None and not isinstance(reward, HerdingRewardConfig):
            raise ValueError(f"reward must be a HerdingRewardConfig or None, got {type(reward).__name__}")
        self.pen_size, self.pen_fraction = pen_size, pen_fraction
        self.reward_config = reward or HerdingRewardConfig()
        self.task_obs_dim = 5

    def _initial_positions(self) -> tuple[np.ndarray, np.ndarray]:
        rng, size = self.np_random, self.world.size
        corner = rng.integers(2, size=2)  # (0|1, 0|1): which corner holds the pen
        low = corner * (size - self.pen_size)
        self.pen_low, self.pen_high = low, low + self.pen_size
        self.pen_centre = low + self.pen_size / 2.0
        herd_centre = rng.uniform(0.35 * size, 0.65 * size, 2)
        angle = rng.uniform(0, 2 * np.pi, self.n_robots)
        ring = rng.uniform(15.0, 25.0, self.n_robots)
        robots = herd_centre + ring[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        return np.clip(robots, 2.0, size - 2.0), self.herd_disc(herd_centre)

    def _reset_task(self) -> None:
        self._update_task()

    def in_pen(self) -> np.ndarray:
        """``(n_cattle,)`` bool: animal centre inside the pen square."""
        pos = self.pasture.cattle_pos
        return np.all((pos >= self.pen_low) & (pos <= self.pen_high), axis=1)

    def _update_task(self) -> None:
        self.in_pen_fraction = float(self.in_pen().mean())
        self.succeeded = self.in_pen_fraction >= self.pen_fraction

    def _reward_terms(self, command: np.ndarray, step_length: np.ndarray) -> dict[str, np.ndarray]:
        c, p, m = self.reward_config, self.pasture, self.n_robots
        centre = self.herd_centre
        to_centroid = length(p.cattle_pos - centre)
        avg_speed = self.path_length / max(self.time, 1e-9)
        path_deviation = self.path_length - length(p.robot_pos - self.start_pos)
        window = min(c.speed_window, self.steps, SPEED_HISTORY)
        rows = (self.steps - np.arange(window)) % SPEED_HISTORY
        recent = self.speed_history[rows]
        speed_std = np.sqrt(np.maximum((recent * recent).mean(axis=0) - recent.mean(axis=0) ** 2, 0.0))
        t_max = self.max_cycles * self.world.dt
        return {
            "target_proximity": rewards.target_proximity_term(
                float(length(centre - self.pen_centre)), c.max_distance, c.target_proximity, m
            ),
            "density": rewards.herd_density_term(to_centroid, c.density_scale, c.density, m),
            "pressure": rewards.pressure_term(
                self.herd.pressure.sum(axis=0), avg_speed, c.pressure, c.pressure_beta
            ),
            "path": rewards.path_term(path_deviation, c.max_travel, c.path),
            "cooperation": rewards.velocity_cooperation_term(p.robot_vel, c.cooperation),
            "speed_smoothness": rewards.speed_smoothness_term(
                speed_std, self.world.robot_max_speed, c.speed_smoothness
            ),
            "time_bonus": rewards.time_bonus_term(m, self.succeeded, self.time, t_max, c.time_bonus),
        }

    def _role_targets(self) -> np.ndarray:
        """Drive points: a line across the herd's pen-to-herd axis, ``DRIVE_BEHIND`` behind its rear edge,
        ``DRIVE_SPACING`` apart, assigned to the robots greedily by distance."""
        p, m = self.pasture, self.n_robots
        centre = self.herd_centre
        to_pen = unit(self.pen_centre - centre)
        side = np.array([-to_pen[1], to_pen[0]])
        rear = np.max((centre - p.cattle_pos) @ to_pen)
        offsets = (np.arange(m) - (m - 1) / 2.0) * DRIVE_SPACING
        slots = centre - (rear + DRIVE_BEHIND) * to_pen + offsets[:, None] * side
        slots = np.clip(slots, 1.0, self.world.size - 1.0)
        targets = np.empty((m, 2))
        for r, j in greedy_assignment(length(p.robot_pos[:, None, :] - slots[None, :, :])):
            targets[r] = slots[j]
        return targets

    def _potential(self) -> np.ndarray:
        size = self.world.size
        herd = HERD_SHAPING * (1.0 - min(float(length(self.herd_centre - self.pen_centre)), size) / size)
        d = np.minimum(length(self._role_targets() - self.pasture.robot_pos), size)
        return herd + ROLE_SHAPING * (1.0 - d / size)

    def _event_terms(self, command: np.ndarray, step_length: np.ndarray) -> dict[str, np.ndarray]:
        return {"success": np.full(self.n_robots, SUCCESS_BONUS * self.succeeded)}

    def _task_observation(self, out: np.ndarray) -> None:
        size = self.world.size
        out[:, :2] = (self.pen_centre - self.pasture.robot_pos) / size
        out[:, 2:4] = (self.pen_centre - self.herd_centre) / size
        out[:, 4] = self.in_pen_fraction

    def _task_metrics(self) -> dict[str, Any]:
        return {"herd_in_pen_fraction": self.in_pen_fraction}

    def _task_load(self) -> float:
        return self.n_cattle / 10  # the herd moves as a flock: one target per ten animals

    def _render_targets(self) -> list[tuple]:
        return [("rect", self.pen_low, self.pen_high, (60, 110, 200), 3)]
