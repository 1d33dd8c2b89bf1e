# noqa: D212, D415
"""
# Ranch Interception

| Import             | `from sb3_ranch.envs import interception_v0`             |
|--------------------|----------------------------------------------------------|
| Actions            | Discrete/Continuous                                      |
| Parallel API       | Yes (native `ParallelEnv`)                               |
| Manual Control     | No                                                       |
| Agents             | `agents= [robot_0, robot_1, robot_2]`                    |
| Agent Count        | 3 (1-10)                                                 |
| Action Shape       | (1) / (2)                                                |
| Action Values      | Discrete(9) / Box(-1.0, 1.0, (2,))                       |
| Observation Shape  | (56,) with the defaults                                  |
| Observation Values | [-1, 1]                                                  |

The herd grazes in the middle of the pasture inside a designated area (a disc of `area_radius` = 30 m);
the robots start side by side 14 m from the herd centre, in a random direction, and have to spread out.
At random times between 6 s and 24 s, `n_runaways` animals break away from the edge of the herd, each in
its own random direction, and walk (1.1 m/s) straight for the area boundary. A runaway is **turned
back** when a robot stands inside its flight zone in front of its shoulder (the point of balance): it
then flees back toward the herd. A robot that chases it from behind drives it on. An animal that leaves
the area has **escaped**.

**Success** (`terminated=True`, `is_success=True`): every runaway turned back, none escaped.
**Failure** (`terminated=True`, `is_success=False`): any animal leaves the designated area.
**Time limit**: `max_cycles` steps of 0.2 s (`truncated=True`, `is_success=False`).

### Dynamics
As in `patrol`: pymunk circles, robots at most 2 m/s, the Stroembom-based herd model of `herd.py`.

### Reward (eq. (9), per robot i)
`LJ(t) = TJ * exp(-c * d_ijl) + KJ / (WX + CS) - PX * ||a_t - a_{t-1}||^2 + nu * mean_j cos(a_i, a_j)
- BM * sum_j 1 / (o_ij + beta)^2 + WC * 1[success]` with d_ijl the distance from robot i to the
interception point of the nearest loose runaway (6 m ahead of it; with no runaway loose, the distance to
a 12 m guard ring around the herd), WX the seconds a runaway had been loose when robot i turned it back
(the term is paid on that step only), a the velocity commands in units of top speed, o_ij the distance
from robot i to animal j. `infos[agent]["reward_terms"]` has the six terms.

### Shaped reward (reward_mode='shaped')
Per robot i and decision (``decision_interval`` control steps):
`r_i = sum_l credit_il * TURN_BONUS * TURN_TIME / (WX_l + TURN_TIME) + GUARD_BONUS * arrived_i
+ SUCCESS_BONUS * success - FAILURE_PENALTY * failure + gamma * Phi_i(s') - Phi_i(s)`
(Ng et al. 1999, gamma = ``shaping_gamma``, Phi = 0 at success or failure, not at the time limit).

- credit_il = 1 on the step robot i turns runaway l back (it stands inside l's flight zone in front of
  its shoulder), WX_l = the seconds l had been loose: eq. (9)'s interception term `KJ / (WX + CS)` as a
  sparse event of the robot that did it, worth more the sooner (TURN_BONUS 5, TURN_TIME 10 s).
- arrived_i = 1 on the step a free robot first comes within `GUARD_REACH` = 2 m of its ring slot, once per
  role assignment; not paid when it already stands there when the slot is assigned (GUARD_BONUS 1).
- success and failure (an animal left the area) are team events (2 each).
- `Phi_i = SHAPING_SCALE * (1 - min(d_i, SHAPING_RANGE) / SHAPING_RANGE)` (2 and 60 m) with d_i the
  distance of robot i to its role target: eq. (9)'s distance d_ijl to the interception point, made per
  robot by the role assignment. Phi_i >= 0, so an idle robot's shaping `(gamma - 1) Phi_i` is <= 0 unless
  its target comes toward it (a runaway walking in).

With potential-based shaping the optimal Q is the unshaped one minus Phi(s), so the gap between heading to
the target and away from it is the gap of the events alone: with the first design (one team turn bonus of
1, gamma 0.95) DQN learned Q ~ -Phi with 0.04 between its best and worst action. The per-robot, decaying
turn bonus gives a chaser a gap of ~1.2 per wasted decision (Monte Carlo, ``decision_interval=5``, a small
sample: 4 chase states in 2 episodes); small team events keep the guards' returns from being dominated by the
team's outcome. With these values MADDQN (``zoo_hparams`` tuning, ``decision_interval=5``, gamma 0.95)
reached 95 % greedy success in 300k timesteps (seed 0); the first design reached 30 %.

Role target (also the ``obs_role_target`` features), from positions the robots observe: each loose
runaway's interception point (`LEAD` = 6 m ahead of it on its escape line) goes to one robot, pairs taken
in increasing robot-to-point distance; the other robots take evenly spaced points on a ring of radius
`ROLE_GUARD_RADIUS` = 16 m around the herd centre (first at angle pi / n_free), pairs in increasing
distance. The assignment is made at reset and redone only when the set of loose runaways changes (a
break-away, a turn); in between each robot keeps its runaway or ring slot (the point follows the animal or
the herd centre). Redoing it every step moved a robot's target by > 3 m on 14 % of decisions under random
play. Going straight to the role target at full speed succeeds in 40/40 episodes (seeds 1000-1039,
``decision_interval`` 1 to 5): a robot that comes from behind drives the runaway on at flight speed
(1.6 m/s < 2 m/s) but overtakes it and is in front of its shoulder before it escapes, so the target does not
have to route around the animal.

### Observation (per robot, all in [-1, 1])
The shared part (see `patrol`), then: area centre relative (2), own distance from the area centre in
units of `area_radius` (1), per runaway slot: relative position (2), escape direction (2), loose flag (1).

### Entity observation (role_hints='local' or 'none')
The shared blocks (`core/entity_view.py`), then `area` (the three area features above) and `runaways`
(`n_runaways` slots: relative position, escape direction, present) listing the loose runaways nearest
first; a runaway not yet broken away or turned back leaves its slot empty. At `local` also
`runaways_local`: per slot the distance to the runaway's interception point (`LEAD` m ahead on its escape
line), the share of teammates closer to that point and the unit vector toward it. With the defaults: 63
features (`none`), 75 (`local`). `state()` ends with the area centre, the runaways' positions and escape
directions and their loose and turned flags.

### Assignment-free shaped reward (role_hints='local' or 'none', reward_mode='shaped')
The events above without the guard slot's (it needs an assignment): the turn bonus of the robot in front
of the shoulder, success and failure. `Phi = SHAPING_SCALE * n_robots * (1 - cost)` for every robot, `cost`
= (sum over loose runaways of the nearest robot's distance to the interception point + `guard_weight`
(default 1) times the mean nearest-robot distance of `n_robots` evenly spaced points of the 16 m guard
ring, world-fixed angles) / (n_runaways + `guard_weight`), distances capped at `SHAPING_RANGE`: eq. (9)'s
`d_ijl` taken by whichever robot is nearest, and a spread-out guard while no runaway is loose.
`reward_mode='difference'`: robot i's `Phi_i` puts in each of the two costs its own share (the cost without
robot i minus the cost, `core/coverage.py`, `marginal_cover`).

### Arguments

``` python
interception_v0.parallel_env(n_robots=3, n_cattle=20, max_cycles=500, continuous_actions=False,
                             render_mode=None, k_nearest=5, world=None, herd=None, predators=None,
                             decision_interval=1, obs_agent_id=False, obs_role_target=False,
                             obs_role_direction=False, reward_mode="paper", shaping_gamma=0.99,
                             role_hints="paper", local_teammate_features=True, common_reward=False,
                             n_runaways=3, area_radius=30.0,
                             breakaway_window=(6.0, 24.0), reward=None, guard_weight=1.0,
                             guard_slots=False)
```

`n_robots`, `n_cattle`, `max_cycles`, `continuous_actions`, `render_mode`, `k_nearest`, `world`, `herd`:
as in `patrol`. `predators` is accepted for a uniform signature; this scenario has no predators.

`n_runaways`: animals that break away per episode, 1-10 (at most `n_cattle`).

`area_radius`: radius of the designated area around the pasture centre (m), 15-49.

`breakaway_window`: (earliest, latest) break-away time (s).

`reward`: an `InterceptionRewardConfig` with the eq. (9) coefficients.

`guard_weight`: at `role_hints="local"` / `"none"` with a shaped reward, the weight of the guard ring's cover
against one loose runaway's in `Phi` (above; 0-100, default 1; `ValueError` at the hinted levels; unused by
`reward_mode="paper"`, like `shaping_gamma`).

`guard_slots`: at `role_hints="local"` / `"none"`, the observation also lists the guard ring's points that
the assignment-free `Phi` asks the team to cover (block `guard`, `n_robots` slots: relative position,
present; nearest first) and at `local` their `guard_local` features (as `runaways_local`'s). The points are
a function of the herd centre alone: no teammate and no assignment enters them (default False: 63 / 75
features become 72 / 96, 90 with `local_teammate_features=False`; `ValueError` at the hinted levels).

`decision_interval`, `obs_agent_id`, `obs_role_target`, `obs_role_direction`, `reward_mode`,
`shaping_gamma`: the learning options of every ranch env (`base.py`): an action is held for
`decision_interval` control steps; a one-hot robot index and the role target (relative position / size,
distance / size, and with `obs_role_direction` the unit vector toward it) are appended to the observation;
`reward_mode="shaped"` is the reward above with `shaping_gamma` = the learner's gamma per decision;
`"difference"` (at `"local"` / `"none"`) its per-robot potential variant (above).

`role_hints`: `"direction"`, `"target"` (the role target above; `obs_role_target` / `obs_role_direction`
are their aliases), `"paper"` (default, without it), `"local"`, `"none"` (the entity observation and its
assignment-free shaped reward); see `patrol` and docs/environments.md, "The hint ladder".

`local_teammate_features`: at `role_hints="local"`, `False` drops the local features that compare
the teammates' positions with the robot's own (`closer_teammates`): an ablation of how much
of the learned coordination they carry.

`common_reward`: every robot receives the team reward (the sum of the robots' rewards), see `base.py`.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.core.config import HerdConfig, InterceptionRewardConfig, PredatorConfig, WorldConfig
from sb3_ranch.envs.core.coverage import cover_cost, marginal_cover
from sb3_ranch.envs.core.entity_obs import Block, entity_block, entity_slots_kernel
from sb3_ranch.envs.core.entity_view import local_block, write_local_features
from sb3_ranch.envs.core.geometry import length
from sb3_ranch.envs.core.roles import ring_points
from sb3_ranch.envs.core.scenario import team_value
from sb3_ranch.envs.interception import rewards
from sb3_ranch.envs.interception.kernels import (
    area_obs_kernel,
    interception_obs_kernel,
    nearest_lead_point_kernel,
)
from sb3_ranch.envs.interception.roles import LEAD, ROLE_GUARD_RADIUS, InterceptionRoles, lead_points
from sb3_ranch.envs.interception.task import GUARD_WEIGHT, InterceptionEvents, InterceptionTask

GUARD_RADIUS = 12.0  # with no runaway loose, robots are drawn to this ring around the herd (m)
# reward_mode="shaped" (docs/environments.md, "Shaped rewards"); the role targets: roles.py
SHAPING_SCALE = 2.0  # Phi_i = SHAPING_SCALE * (1 - min(d_i, SHAPING_RANGE) / SHAPING_RANGE)
SHAPING_RANGE = 60.0  # m
TURN_BONUS = 5.0  # paid to the robot that turns a runaway back (it stands in front of the shoulder) ...
TURN_TIME = 10.0  # ... times TURN_TIME / (seconds loose + TURN_TIME)
GUARD_BONUS = 1.0  # paid once per role assignment to a free robot that reaches its ring slot (GUARD_REACH)
SUCCESS_BONUS = 2.0
FAILURE_PENALTY = 2.0  # an animal escaped


class InterceptionEnv(InterceptionTask):
    """The interception env: the task of ``task.py`` with its observation and its rewards (module docs)."""

    metadata = {**InterceptionTask.metadata, "name": "interception_v0"}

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
        n_runaways: int = 3,
        area_radius: float = 30.0,
        breakaway_window: tuple[float, float] = (6.0, 24.0),
        reward: InterceptionRewardConfig | None = None,
        guard_weight: float = GUARD_WEIGHT,
        guard_slots: bool = False,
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
            n_runaways=n_runaways,
            area_radius=area_radius,
            breakaway_window=breakaway_window,
            reward=reward,
            guard_weight=guard_weight,
            guard_slots=guard_slots,
        )

    def _reset_task(self) -> None:
        super()._reset_task()
        self._roles = InterceptionRoles(self.n_robots)  # the sticky role assignment (roles.py)

    def _interception_distance(self) -> np.ndarray:
        """d_ijl: robot to the nearest loose runaway's interception point (or to the herd's guard ring)."""
        p = self.pasture
        if np.count_nonzero(self.loose):  # the nearest loose runaway's lead point (roles.py)
            out = np.empty(self.n_robots)
            nearest_lead_point_kernel(
                p.robot_pos, p.cattle_pos, self.runaway_animal, self.escape_dir, LEAD, self.loose, out
            )
            return out
        return np.abs(length(p.robot_pos - self.herd_centre) - GUARD_RADIUS)

    def _reward_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: InterceptionEvents
    ) -> dict[str, np.ndarray]:
        c, p = self.reward_config, self.pasture
        terms = rewards.interception_terms(
            events.credit, events.loose_time, command, self.prev_action, p.robot_pos, p.cattle_pos,
            self.succeeded, c.interception, c.interception_const, c.smoothness, c.cooperation, c.proximity,
            c.proximity_beta, c.completion,
        )  # fmt: skip
        distance = rewards.decayed_distance_term(self._interception_distance(), c.distance, c.decay)
        return {"decayed_distance": distance, **dict(zip(rewards.INTERCEPTION_TERMS, terms, strict=True))}

    def _role_targets(self) -> np.ndarray:
        """Loose runaways' interception points go to the robots nearest to them (greedy, one robot each);
        the other robots take evenly spaced guard points on a ring around the herd (greedy). Cached per
        ``_state_version`` (each control step, a teleport): the shaping and the observation read it up to
        three times per decision."""
        p = self.pasture
        return self._roles.targets(
            self._state_version, p.robot_pos, p.cattle_pos, self.runaway_animal, self.escape_dir, self.loose,
            self.herd_centre,
        )  # fmt: skip

    def set_positions(
        self, robot_pos: np.ndarray | None = None, cattle_pos: np.ndarray | None = None
    ) -> None:
        super().set_positions(robot_pos, cattle_pos)
        self._roles.invalidate()  # a teleport redoes the role assignment

    def _potential(self) -> np.ndarray:
        d = np.minimum(length(self._role_targets() - self.pasture.robot_pos), SHAPING_RANGE)
        return SHAPING_SCALE * (1.0 - d / SHAPING_RANGE)

    def _event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: InterceptionEvents
    ) -> dict[str, np.ndarray]:
        targets = self._role_targets()  # also redoes the assignment when the loose set changed
        arrived = self._roles.guard_arrivals(targets, self.pasture.robot_pos)
        guard = {"guard": GUARD_BONUS * arrived.astype(np.float64)}
        return {**guard, **self._free_event_terms(command, step_length, events)}

    def _task_observation(self, out: np.ndarray) -> None:
        p = self.pasture
        interception_obs_kernel(
            self.area_centre, self.area_radius, p.cattle_pos, self.runaway_animal, self.escape_dir,
            self.loose, p.robot_pos, self.world.size, out,
        )  # fmt: skip

    # ---- role_hints="local" / "none" (module docs, "Entity observation")
    def _entity_blocks(self, local: bool) -> list[Block]:
        r, mates = self.n_runaways, self.local_teammate_features
        targets = [("runaways", r)] + ([("guard", self.n_robots)] if self.guard_slots else [])
        blocks = [
            Block("area", 1, ("rel_x", "rel_y", "radius_share")),
            entity_block("runaways", r, ("escape_x", "escape_y")),
            *([entity_block("guard", self.n_robots)] if self.guard_slots else []),
        ]
        return [*blocks, *(local_block(name, n, mates) for name, n in targets)] if local else blocks

    def _entity_observation(self, views: dict[str, np.ndarray]) -> None:
        p, size = self.pasture, self.world.size
        area_obs_kernel(self.area_centre, p.robot_pos, size, self.area_radius, views["area"][:, 0])
        animals = p.cattle_pos[np.maximum(self.runaway_animal, 0)]
        entity_slots_kernel(
            p.robot_pos, animals, self.escape_dir, self.loose, False, False, size, views["runaways"]
        )
        if "runaways_local" in views:  # the point to reach lies LEAD metres ahead of the runaway
            slots = views["runaways"]
            ahead = LEAD / size  # the interception point, in the observation's units
            features = self.obs_layout.block("runaways_local").features
            write_local_features(views, "runaways", slots[..., :2] + ahead * slots[..., 2:4], features)
        if "guard" in views:  # the potential's guard ring points, nearest first (all present)
            ring, n = self._guard_ring(), self.n_robots
            no_features, everyone = np.zeros((n, 0)), np.ones(n, dtype=bool)
            entity_slots_kernel(p.robot_pos, ring, no_features, everyone, False, False, size, views["guard"])
            if "guard_local" in views:
                features = self.obs_layout.block("guard_local").features
                write_local_features(views, "guard", features=features)

    def coordination_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The loose runaways' interception points (``LEAD`` m ahead on their escape lines)."""
        return lead_points(self.pasture.cattle_pos, self.runaway_animal, self.escape_dir), self.loose

    def _guard_ring(self) -> np.ndarray:
        """``n_robots`` evenly spaced points on the ``ROLE_GUARD_RADIUS`` ring around the herd (world-fixed
        angles): what the entity levels' potential asks the team to cover while no runaway is loose."""
        n = self.n_robots
        return ring_points(self.herd_centre, ROLE_GUARD_RADIUS, n, np.pi / n)

    def _free_potential(self) -> np.ndarray:
        """``Phi = SHAPING_SCALE * n_robots * (1 - cost)`` for every robot, ``cost`` = (sum over loose
        runaways of the nearest robot's distance to the interception point + ``guard_weight`` * the guard
        ring's mean nearest-robot distance) / (n_runaways + ``guard_weight``), distances capped at
        ``SHAPING_RANGE``: eq. (9)'s ``d_ijl`` taken by whichever robot is nearest, no assignment."""
        pos, r, w = self.pasture.robot_pos, self.n_runaways, self.guard_weight
        points, loose = self.coordination_targets()
        ring, every = self._guard_ring(), np.ones(self.n_robots, dtype=bool)
        if self.reward_mode == "difference":  # each robot's own share of both covers (coverage.py)
            chase = r * marginal_cover(pos, points, loose, SHAPING_RANGE)
            guard = marginal_cover(pos, ring, every, SHAPING_RANGE)
            return SHAPING_SCALE * self.n_robots * (chase + w * guard) / (r + w)
        chase = r * cover_cost(pos, points, loose, SHAPING_RANGE)
        guard = cover_cost(pos, ring, every, SHAPING_RANGE)
        cost = (chase + w * guard) / (r + w)
        return team_value(self.n_robots, SHAPING_SCALE * self.n_robots * (1.0 - cost))

    def _free_event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: InterceptionEvents
    ) -> dict[str, np.ndarray]:
        """The events no assignment enters (the role levels add the guard slot's): the turn, success and
        failure (module docs, "Shaped reward")."""
        m = self.n_robots
        # eq. (9)'s KJ / (WX + CS) in shaped form: the robot(s) in front of the shoulder, more the sooner
        # (no credit: the product is exactly 0, every factor being positive; skipped)
        turned = (
            events.credit @ (TURN_BONUS * TURN_TIME / (events.loose_time + TURN_TIME))
            if events.n_turned
            else np.zeros(m)
        )
        return {
            "turned": turned,
            "success": team_value(m, SUCCESS_BONUS * self.succeeded),
            "failure": team_value(m, -FAILURE_PENALTY * self.failed),
        }
