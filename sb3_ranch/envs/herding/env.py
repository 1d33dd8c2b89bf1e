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

### Shaped reward (reward_mode='shaped')
Per robot i and decision: task events + `F = shaping_gamma * Phi_i(s') - Phi_i(s)` (Ng et al. 1999),
`Phi_i = 0` at the terminal (success) state.

- **Drive points** (the role targets): a line across the pen-to-herd axis, `DRIVE_BEHIND` (4.5 m) behind
  the herd's rear edge (its farthest animal from the pen, measured along that axis), `DRIVE_SPACING` (5 m)
  apart; the heuristic's driving arc. Point j (left to right looking from the herd to the pen) goes to
  robot j (`ROLE_ORDER = "index"`, the default; use it with `obs_agent_id`), or the points go to the
  robots greedily by distance (`"greedy"`). Index order keeps each robot's target (and its `Phi`) from
  jumping when two robots swap ranks: MADDQN 90 % vs 45-50 % with greedy points (same settings).
- **Potential** `Phi_i = HERD_SHAPING * (1 - D / size) + ROLE_SHAPING * max(0, 1 - d_i / ROLE_RANGE)`,
  with `D` the herd-to-pen distance of eq. (10) (`d_cent_to_target`) taken per animal: the mean distance to
  the pen square of the `ceil(pen_fraction * n_cattle)` animals nearest the pen, 0 exactly when the success
  rule holds, so stragglers count; and `d_i` robot i's distance to its drive point. `0 <= Phi_i <=
  HERD_SHAPING + ROLE_SHAPING`, so an idle robot's shaping `(gamma - 1) Phi_i` is never positive.
- **Events** (sparse, the same for every robot): `progress`: `PROGRESS_BONUS` each time `D` reaches a
  multiple of `PROGRESS_RING` (5 m) it has not reached before in the episode (each ring pays once, so
  pushing the herd back and forth earns nothing); `success`: `SUCCESS_BONUS`, larger than the largest
  `Phi`, so the success step (where `Phi` drops to 0) always pays.
- Why events and not the potential alone: a learned value cancels a potential exactly (`Q_shaped = Q -
  Phi`), so with the success bonus alone ~30-60 decisions away the learner's action gaps vanish
  (measured in the herding tuning notes: 0 % success, Q(follow) - Q(stay) = -0.0002).
- Tuned use (`zoo_hparams`): `decision_interval=10`, `shaping_gamma=0.97` (= the learner's gamma per
  decision), `obs_agent_id=True`, `obs_role_target=True`.

### Entity observation (role_hints='local' or 'none')
The shared blocks (`core/entity_view.py`), then `pen` (the five pen features above). At `local` also
`drive_local` (`herding/drive.py`), computed from the robot's own observation: the drive point
`DRIVE_BEHIND` behind the herd's rear edge (estimated from the observed spread) on the pen-to-herd axis,
relative (2), its distance (1), the share of teammates closer to it (1), the share of teammates to the
robot's left along the drive line (1) and the unit vector toward it (2). With the defaults: 50 features
(`none`), 57 (`local`). `state()`
ends with the pen centre, the pen side / size and the fraction of the herd in the pen.

### Assignment-free shaped reward (role_hints='local' or 'none', reward_mode='shaped')
`Phi = HERD_SHAPING * (1 - D / size) + ROLE_SHAPING * n_robots * (1 - cover)` for every robot, `cover` the
mean over the drive points (the line above, no robot attached) of the nearest robot's distance, capped at
`ROLE_RANGE`, / `ROLE_RANGE`; `D` as above (eq. (10)'s herd-to-pen distance). Events: the progress ring
bonus is paid to the robots pressing the herd in that step (inside some animal's flight zone; to every
robot if none is: the herd walked on), success to every robot.
`reward_mode='difference'`: the drive line's part is robot i's own share (`cover` without robot i minus
`cover`, `core/coverage.py`, `marginal_cover`); the herd's part stays the team's.

### Arguments

``` python
herding_v0.parallel_env(n_robots=3, n_cattle=20, max_cycles=500, continuous_actions=False,
                        render_mode=None, k_nearest=5, world=None, herd=None, predators=None,
                        decision_interval=1, obs_agent_id=False, obs_role_target=False,
                        obs_role_direction=False, reward_mode="paper", shaping_gamma=0.99,
                        role_hints="paper", local_teammate_features=True, common_reward=False,
                        pen_size=20.0, pen_fraction=0.9, reward=None)
```

`n_robots`, `n_cattle`, `max_cycles`, `continuous_actions`, `render_mode`, `k_nearest`, `world`, `herd`:
as in `patrol`. `predators` is accepted for a uniform signature; this scenario has no predators.

`decision_interval`: control steps of 0.2 s one action is held for (rewards summed over them).

`obs_agent_id`: append a one-hot robot index to the observation.

`obs_role_target`: append the robot's drive point (see below): relative position / size (2), distance /
size (1). `obs_role_direction`: also the unit vector toward it (2). The two are aliases of
`role_hints="target"` / `"direction"`.

`role_hints`: `"direction"`, `"target"` (the drive point above), `"paper"` (default, without it),
`"local"`, `"none"` (the entity observation and its assignment-free shaped reward); see `patrol` and
docs/environments.md, "The hint ladder".

`reward_mode`: `"paper"` (eq. (10) above), `"shaped"` or, at `"local"` / `"none"`, `"difference"` (below).
`shaping_gamma`: the gamma of the shaping term; it must equal the learner's gamma per decision.

`pen_size`: side of the square pen (m), 5-50.

`pen_fraction`: share of the herd that must be inside the pen for success, (0, 1].

`reward`: a `HerdingRewardConfig` with the eq. (10) coefficients.

`local_teammate_features`: at `role_hints="local"`, `False` drops the local features that compare
the teammates' positions with the robot's own (`closer_teammates`, `left_teammates`): an ablation of how much
of the learned coordination they carry.

`common_reward`: every robot receives the team reward (the sum of the robots' rewards), see `base.py`.
"""

from __future__ import annotations

import math

import numpy as np

from sb3_ranch.envs.core.base import SHAPED_MODES, SPEED_HISTORY
from sb3_ranch.envs.core.config import HerdConfig, HerdingRewardConfig, PredatorConfig, WorldConfig
from sb3_ranch.envs.core.coverage import cover_cost, marginal_cover
from sb3_ranch.envs.core.entity_obs import Block, kept_features, select_features
from sb3_ranch.envs.core.geometry import length, unit
from sb3_ranch.envs.core.roles import greedy_assignment
from sb3_ranch.envs.core.scenario import team_value
from sb3_ranch.envs.herding import rewards
from sb3_ranch.envs.herding.drive import (
    DRIVE_BEHIND,
    DRIVE_LOCAL_FEATURES,
    DRIVE_SPACING,
    PEN_FEATURES,
    drive_local_features,
)
from sb3_ranch.envs.herding.kernels import pen_obs_kernel
from sb3_ranch.envs.herding.task import HerdingTask

# reward_mode="shaped" (docs/environments.md, "Shaped rewards"; module docs, "Shaped reward")
ROLE_ORDER = "index"  # drive point j goes to robot j ("index") or by greedy distance ("greedy")
HERD_SHAPING = 2.0  # weight of the team part of Phi (eq. (10)'s herd-to-pen distance, per animal)
ROLE_SHAPING = 2.5  # weight of the robot's own part of Phi (distance to its drive point)
ROLE_RANGE = 50.0  # the robot part is linear in the drive-point distance up to this distance (m), then 0
SUCCESS_BONUS = 50.0  # > HERD_SHAPING + ROLE_SHAPING = max Phi: the success step always pays
PROGRESS_RING = 5.0  # herd-progress event: the herd-to-pen distance reaches a new multiple of this (m) ...
PROGRESS_BONUS = 2.0  # ... for the first time in the episode: this much per ring, to every robot


class HerdingEnv(HerdingTask):
    """The herding env: the task of ``task.py`` with its observation and its rewards (module docs)."""

    metadata = {**HerdingTask.metadata, "name": "herding_v0"}

    def __init__(
        self,
        n_robots: int = 3,
        n_cattle: int = 20,
        max_cycles: int = 500,
        continuous_actions: bool = False,
        render_mode: str | None = None,
        k_nearest: int = 5,
        world: WorldConfig | None = None,
        herd: HerdConfig | None = None,
        predators: PredatorConfig | None = None,
        decision_interval: int = 1,
        obs_agent_id: bool = False,
        obs_role_target: bool = False,
        obs_role_direction: bool = False,
        reward_mode: str = "paper",
        shaping_gamma: float = 0.99,
        role_hints: str = "paper",
        local_teammate_features: bool = True,
        common_reward: bool = False,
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
            obs_role_direction=obs_role_direction,
            reward_mode=reward_mode,
            shaping_gamma=shaping_gamma,
            role_hints=role_hints,
            local_teammate_features=local_teammate_features,
            common_reward=common_reward,
            pen_size=pen_size,
            pen_fraction=pen_fraction,
            reward=reward,
        )

    def _reset_task(self) -> None:
        super()._reset_task()
        self._role_version = -1  # the drive point cache (_role_targets) is empty
        if self.reward_mode in SHAPED_MODES:
            self._best_ring = math.ceil(self.herd_pen_distance() / PROGRESS_RING)

    def _reward_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: None
    ) -> dict[str, np.ndarray]:
        c, p, m = self.reward_config, self.pasture, self.n_robots
        window = min(c.speed_window, self.steps, SPEED_HISTORY)  # delta_speed: std of the last `window`
        terms, to_centroid, to_pen, pressure_ratio, path_exponent = rewards.herding_terms(
            p.robot_pos, p.robot_vel, self.start_pos, self.path_length, self.speed_history,
            self.steps % SPEED_HISTORY, window, p.cattle_pos, self.herd_centre, self.pen_centre,
            np.add.reduce(self.herd.pressure, axis=0), self.time, self.succeeded,
            self.max_cycles * self.world.dt, self.world.robot_max_speed, c.cooperation, c.speed_smoothness,
            c.time_bonus, c.pressure_beta, c.max_travel,
        )  # fmt: skip
        return {
            "target_proximity": rewards.target_proximity_term(to_pen, c.max_distance, c.target_proximity, m),
            "density": rewards.herd_density_term(to_centroid, c.density_scale, c.density, m),
            "pressure": rewards.pressure_term(pressure_ratio, c.pressure),
            "path": rewards.path_term(path_exponent, c.path),
            **dict(zip(rewards.HERDING_TERMS, terms, strict=True)),
        }

    def _role_targets(self) -> np.ndarray:
        """The drive points of :meth:`_drive_points`, cached per ``_state_version``: the shaping and
        the observation read them at the same state, once each per decision."""
        if self._role_version != self._state_version:
            self._role_points, self._role_version = self._drive_points(), self._state_version
        return self._role_points

    def _drive_points(self) -> np.ndarray:
        """Each robot's drive point (module docs, "Shaped reward"): point ``j`` of :meth:`drive_line`
        belongs to robot ``j`` (``ROLE_ORDER="index"``) or the points go to the robots greedily by distance
        (``"greedy"``)."""
        slots = self.drive_line()
        if ROLE_ORDER == "index":
            return slots
        targets = np.empty((self.n_robots, 2))
        for r, j in greedy_assignment(length(self.pasture.robot_pos[:, None, :] - slots[None, :, :])):
            targets[r] = slots[j]
        return targets

    def drive_line(self) -> np.ndarray:
        """``(n_robots, 2)``: the drive points, a line across the herd's pen-to-herd axis, ``DRIVE_BEHIND``
        behind its rear edge, ``DRIVE_SPACING`` apart, left to right seen from the herd toward the pen
        (no robot attached to them)."""
        centre, m = self.herd_centre, self.n_robots
        to_pen = unit(self.pen_centre - centre)
        side = np.array([-to_pen[1], to_pen[0]])
        rear = np.max((centre - self.pasture.cattle_pos) @ to_pen)
        offsets = (np.arange(m) - (m - 1) / 2.0) * DRIVE_SPACING
        slots = centre - (rear + DRIVE_BEHIND) * to_pen + offsets[:, None] * side
        return np.clip(slots, 1.0, self.world.size - 1.0)

    def _potential(self) -> np.ndarray:
        """``Phi_i = HERD_SHAPING (1 - D / size) + ROLE_SHAPING max(0, 1 - d_i / ROLE_RANGE)`` with ``D`` the
        herd-to-pen distance (eq. (10)'s ``d_cent_to_target``, per animal: :meth:`herd_pen_distance`) and
        ``d_i`` robot ``i``'s distance to its drive point; ``0 <= Phi_i <= HERD_SHAPING + ROLE_SHAPING``."""
        d = length(self._role_targets() - self.pasture.robot_pos)
        return self._herd_potential() + ROLE_SHAPING * np.maximum(0.0, 1.0 - d / ROLE_RANGE)

    def _herd_potential(self) -> float:
        """The team part of ``Phi``: ``HERD_SHAPING (1 - D / size)``, ``D`` = :meth:`herd_pen_distance`."""
        size = self.world.size
        return HERD_SHAPING * (1.0 - min(self.herd_pen_distance(), size) / size)

    def _free_potential(self) -> np.ndarray:
        """Entity levels: ``Phi = herd part + ROLE_SHAPING * n_robots * (1 - cover)`` for every robot, with
        ``cover`` the mean over the drive points of the nearest robot's distance (capped at
        ``ROLE_RANGE``, / ``ROLE_RANGE``): the drive line taken by whichever robots are nearest."""
        line, m = self.drive_line(), self.n_robots
        if self.reward_mode == "difference":
            # the herd's part stays the team's; the drive line's is each robot's own share (coverage.py)
            share = marginal_cover(self.pasture.robot_pos, line, np.ones(m, dtype=bool), ROLE_RANGE)
            return self._herd_potential() + ROLE_SHAPING * m * share
        cost = cover_cost(self.pasture.robot_pos, line, np.ones(m, dtype=bool), ROLE_RANGE)
        return team_value(m, self._herd_potential() + ROLE_SHAPING * m * (1.0 - cost))

    def _event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: None
    ) -> dict[str, np.ndarray]:
        """Success, and herd progress: the herd-to-pen distance first reaching ``k * PROGRESS_RING`` for a
        ring ``k`` it has not reached before in this episode (each ring pays once; 0 while the herd stays)."""
        m = self.n_robots
        return {
            "progress": team_value(m, PROGRESS_BONUS * self._new_rings()),
            "success": team_value(m, SUCCESS_BONUS * self.succeeded),
        }

    def _new_rings(self) -> int:
        """Progress rings (``PROGRESS_RING`` multiples of the herd-to-pen distance) first reached now."""
        ring = math.ceil(self.herd_pen_distance() / PROGRESS_RING)
        new_rings = max(0, self._best_ring - ring)
        self._best_ring = min(self._best_ring, ring)
        return new_rings

    def _free_event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: None
    ) -> dict[str, np.ndarray]:
        """Entity levels: herd progress paid to the robots that press the herd in the step (inside some
        animal's flight zone; to every robot if none does: the herd walked on by itself), success to all."""
        pressing = np.add.reduce(self.herd.pressure, axis=0) > 0.0
        credit = pressing if np.count_nonzero(pressing) else np.ones(self.n_robots, dtype=bool)
        return {
            "progress": PROGRESS_BONUS * self._new_rings() * credit.astype(np.float64),
            "success": team_value(self.n_robots, SUCCESS_BONUS * self.succeeded),
        }

    def _task_observation(self, out: np.ndarray) -> None:
        pen_obs_kernel(
            self.pen_centre,
            self.pasture.robot_pos,
            self.herd_centre,
            self.world.size,
            self.in_pen_fraction,
            out,
        )

    # ---- role_hints="local" / "none" (module docs, "Entity observation")
    def _entity_blocks(self, local: bool) -> list[Block]:
        blocks = [Block("pen", 1, PEN_FEATURES)]
        features = kept_features(DRIVE_LOCAL_FEATURES, self.local_teammate_features)
        return [*blocks, Block("drive_local", 1, features)] if local else blocks

    def _entity_observation(self, views: dict[str, np.ndarray]) -> None:
        pen = views["pen"][:, 0]
        self._task_observation(pen)
        if "drive_local" in views:
            size = self.world.size
            values = drive_local_features(views["herd"][:, 0], pen, views["teammates"], size)
            kept = self.obs_layout.block("drive_local").features
            views["drive_local"][:, 0] = select_features(values, DRIVE_LOCAL_FEATURES, kept)

    def coordination_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The drive points (:meth:`drive_line`), all open."""
        return self.drive_line(), np.ones(self.n_robots, dtype=bool)
