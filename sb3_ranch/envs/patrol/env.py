# noqa: D212, D415
"""
# Ranch Patrol

| Import             | `from sb3_ranch.envs import patrol_v0`                   |
|--------------------|----------------------------------------------------------|
| Actions            | Discrete/Continuous                                      |
| Parallel API       | Yes (native `ParallelEnv`)                               |
| Manual Control     | No                                                       |
| Agents             | `agents= [robot_0, robot_1, robot_2]`                    |
| Agent Count        | 3 (1-10)                                                 |
| Action Shape       | (1) / (2)                                                |
| Action Values      | Discrete(9) / Box(-1.0, 1.0, (2,))                       |
| Observation Shape  | (62,) with the defaults                                  |
| Observation Values | [-1, 1]                                                  |

The robots patrol a 100 m x 100 m fenced pasture point by point: every patrol waypoint must be visited
(a robot within `waypoint_radius` of it), and every predator that appears at the fence must be detected
(inside a robot's 12 m sensor range) before it reaches the grazing herd. Predators appear at random times
in the first 20 s and walk at 1 m/s toward the nearest animal; a detected predator is driven off.

**Success** (`terminated=True`, `is_success=True`): every waypoint visited and every predator detected.
**Failure** (`terminated=True`, `is_success=False`): a predator comes within 4 m of an animal.
**Time limit**: `max_cycles` steps of 0.2 s (`truncated=True`, `is_success=False`).

### Dynamics
Robots are pymunk circles (radius 0.5 m, top speed 2 m/s, acceleration 6 m/s^2) that collide with each
other, the cattle and the fences. The herd follows the Stroembom-based cattle model of `herd.py`: it
grazes until a robot enters an animal's flight zone (about 9 m), then flees at 1.6 m/s.

### Reward (eq. (8), per robot i)
`JL(i, t) = alpha * S_cover,i(t) / S_total + delta * (1 - b_i/b_max) + psi * coll(i, t) + kappa * jc(i, t)
- tau * U(i, t)` with the target area the union of the waypoint discs (S_cover,i(t): waypoint discs first
reached by robot i at step t), b_i the distance to the herd centre, coll the contacts started, jc the
predators detected, U the metres moved that did not bring the robot closer to its nearest open target
(unvisited waypoint or undetected predator; the herd's guard ring once none is left).
`infos[agent]["reward_terms"]` has the five terms.

### Shaped reward (reward_mode='shaped')
Per robot i and decision (``decision_interval`` control steps):
`r_i = TARGET_BONUS * (waypoints robot i newly reaches + predators it newly detects) + SUCCESS_BONUS *
success - FAILURE_PENALTY * failure + gamma * Phi_i(s') - Phi_i(s)` (Ng et al. 1999, gamma =
``shaping_gamma``, Phi = 0 at success or failure, not at the time limit). The target bonus is the robot's
own event (eq. (8)'s coverage and detection terms are per robot too); success and failure are team events.
`Phi_i = SHAPING_SCALE * (1 - d_i / size)` with d_i the distance of robot i to its role target: eq. (8)'s
distance to the nearest open target (the quantity behind `U`), made per robot by the role assignment so
that robots split up. Phi_i >= 0, so an idle robot's shaping `(gamma - 1) Phi_i` is <= 0 unless its
target comes toward it (a predator walking in). Why the bonus is large and individual: at convergence
`Q_shaped(s, a) = Q(s, a) - Phi(s)`, so the shaping leaves the action gaps of the event rewards alone.
With a bonus of 1 paid to every robot, MADDQN's greedy heading matched the role target's at chance level
after 200k timesteps (0 % success); with 10 paid to the robot that earns it: 25 % at 200k, 65 % at 350k
(MADDQN, seed 0, decision_interval 5, gamma 0.95 per decision; patrol tuning notes).

Role target (also the ``obs_role_target`` features), from positions the robots observe: active undetected
predators first, each to one robot, pairs taken in increasing robot-predator distance (the heuristic
chases predators first: they end the episode); the other robots take distinct unvisited waypoints, pairs
in increasing distance; a robot left over (no predator, no waypoint for it) goes to the nearest point of
the herd's guard ring (radius `GUARD_RADIUS` = 15 m around the herd centre). The assignment is made at
reset and redone only when the set of open targets changes (a waypoint visited, a predator appearing or
detected); in between each robot keeps its target (a predator target follows the predator). Redoing it
at every step made targets flip as robots moved: under random play the shaping's standard deviation per
decision was ~1 against a 0.2 difference between heading toward and away from the target. Following the
role target at full speed succeeds in 20/20 episodes (seeds 1000-1019, ``decision_interval=5``), like the
heuristic.

### Observation (per robot, all in [-1, 1])
`[own position (2), own velocity (2), time left (1), other robots' relative positions (2 * (n-1)) and
relative velocities (2 * (n-1)), herd centre relative (2), herd mean velocity (2), herd spread (1),
k nearest animals' relative positions (2k) and velocities (2k), waypoints: relative position + visited
flag (3 * n_waypoints), predators: relative position + active flag (3 * n_predators)]`.
Positions are divided by the pasture size, velocities by the robots' top speed.

### Entity observation (role_hints='local' or 'none')
The shared blocks (`self`, `teammates`, `herd`, `cattle`: `core/entity_view.py`), then `waypoints`
(`n_waypoints` slots: relative position, present) listing the unvisited waypoints nearest first, and
`predators` (`n_predators` slots, the same features) listing the active undetected predators nearest first;
a visited waypoint or a detected predator leaves its slot empty (zeros). At `local` also `waypoints_local`
and `predators_local`: per slot the distance, the share of teammates closer to that target and the unit
vector toward it. With the defaults: 69 features (`none`), 101 (`local`). `state()` ends with the
waypoints (centred positions), their visited flags and the predators' active and detected flags.

### Assignment-free shaped reward (role_hints='local' or 'none', reward_mode='shaped')
The same events as above (they are the robot's own or the team's), and `Phi = COVER_SHAPING * n_robots * (1
- cover)` for every robot, with `cover` the mean over all waypoints and predators of the distance from an
open one to its nearest robot (a done target counts 0), / size: eq. (8)'s distance to the open targets,
taken by whichever robot is nearest, as mpe2's `simple_spread` rewards landmark coverage. No robot is
attached to a target. `reward_mode='difference'`: robot i's `Phi_i = COVER_SHAPING * n_robots * share_i`,
`share_i` = `cover` without robot i minus `cover` (`core/coverage.py`, `marginal_cover`).

### Actions
Discrete: 0 = stay, 1-8 = full speed toward heading (k-1) * 45 degrees (1 = +x, 3 = +y). Continuous: a
velocity command in units of top speed (norm clipped to 1).

### Arguments

``` python
patrol_v0.parallel_env(n_robots=3, n_cattle=20, max_cycles=500, continuous_actions=False,
                       render_mode=None, k_nearest=5, world=None, herd=None, predators=None,
                       decision_interval=1, obs_agent_id=False, obs_role_target=False,
                       obs_role_direction=False, reward_mode="paper", shaping_gamma=0.99,
                       role_hints="paper", local_teammate_features=True, common_reward=False,
                       n_waypoints=6, n_predators=2, waypoint_radius=3.0,
                       reward=None)
```

`n_robots`: number of robots, 1-10.

`n_cattle`: herd size, 1-200.

`max_cycles`: steps (0.2 s each) until truncation.

`continuous_actions`: `Box(-1, 1, (2,))` velocity commands instead of `Discrete(9)`.

`render_mode`: `None`, `"human"` (pygame window) or `"rgb_array"`.

`k_nearest`: number of nearest animals listed in the observation.

`world`, `herd`, `predators`: `WorldConfig`, `HerdConfig`, `PredatorConfig` overrides.

`n_waypoints`: patrol waypoints, 1-20, drawn at least 15 m apart.

`n_predators`: predators per episode, 0-10.

`waypoint_radius`: a waypoint is visited when a robot is this close (m).

`reward`: a `PatrolRewardConfig` with the eq. (8) coefficients.

`decision_interval`, `obs_agent_id`, `obs_role_target`, `obs_role_direction`, `reward_mode`,
`shaping_gamma`: the learning options of every ranch env (`base.py`): an action is held for
`decision_interval` control steps; a one-hot robot index and the role target (relative position / size,
distance / size, and with `obs_role_direction` the unit vector toward it) are appended to the observation;
`reward_mode="shaped"` is the reward above with `shaping_gamma` = the learner's gamma per decision;
`"difference"` (at `"local"` / `"none"`) its per-robot potential variant (above).

`role_hints`: how much of the team's plan the env hands over (`core/hints.py`, docs/environments.md, "The
hint ladder"): `"direction"` and `"target"` append the role target above (the scripted assignment; the
flags `obs_role_target` / `obs_role_direction` are aliases of these two), `"paper"` (default) is the
observation above without it, `"local"` and `"none"` the entity observation with its assignment-free
shaped reward.

`local_teammate_features`: at `role_hints="local"`, `False` drops the local features that compare
the teammates' positions with the robot's own (`closer_teammates`): an ablation of how much
of the learned coordination they carry.

`common_reward`: every robot receives the team reward (the sum of the robots' rewards), see `base.py`.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.core.config import HerdConfig, PatrolRewardConfig, PredatorConfig, WorldConfig
from sb3_ranch.envs.core.coverage import cover_cost, marginal_cover
from sb3_ranch.envs.core.entity_obs import Block, entity_block, entity_slots_kernel
from sb3_ranch.envs.core.entity_view import local_block, write_local_features
from sb3_ranch.envs.core.geometry import length, unit
from sb3_ranch.envs.core.roles import greedy_assignment
from sb3_ranch.envs.core.scenario import team_value
from sb3_ranch.envs.patrol import rewards
from sb3_ranch.envs.patrol.kernels import relative_slots_kernel
from sb3_ranch.envs.patrol.task import GUARD_RADIUS, PatrolEvents, PatrolTask

# reward_mode="shaped" (docs/environments.md, "Shaped rewards")
SHAPING_SCALE = 10.0  # Phi_i = SHAPING_SCALE * (1 - d_i / size), d_i: distance to the robot's role target
TARGET_BONUS = 10.0  # paid to the robot that reaches a waypoint or detects a predator (its own event)
SUCCESS_BONUS = 5.0  # paid to every robot when the episode succeeds
FAILURE_PENALTY = 5.0  # charged to every robot when a predator reaches the herd
COVER_SHAPING = SHAPING_SCALE  # entity levels: Phi = COVER_SHAPING * n_robots * (1 - cover cost), per robot


class PatrolEnv(PatrolTask):
    """The patrol env: the task of ``task.py`` with its observation and its rewards (module docs)."""

    metadata = {**PatrolTask.metadata, "name": "patrol_v0"}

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
        n_waypoints: int = 6,
        n_predators: int = 2,
        waypoint_radius: float = 3.0,
        reward: PatrolRewardConfig | None = None,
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
            n_waypoints=n_waypoints,
            n_predators=n_predators,
            waypoint_radius=waypoint_radius,
            reward=reward,
        )

    def _reset_task(self) -> None:
        super()._reset_task()
        self._role_key: bytes | None = None  # role assignment cache (_role_targets)

    def _reward_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: PatrolEvents
    ) -> dict[str, np.ndarray]:
        c, p = self.reward_config, self.pasture
        terms = rewards.patrol_terms(
            new_waypoints=events.new_waypoints,
            waypoint_area=np.pi * self.waypoint_radius**2,
            robot_pos=p.robot_pos,
            herd_centre=self.herd_centre,
            collisions=p.step_collisions,
            detected=events.new_detections,
            step_length=step_length,
            progress=events.progress,
            n_waypoints=self.n_waypoints,
            alpha=c.coverage,
            b_max=c.monitor_distance,
            delta=c.herd_closeness,
            psi=c.collision,
            kappa=c.predator_detected,
            tau=c.unnecessary_movement,
        )
        return dict(zip(rewards.PATROL_TERMS, terms, strict=True))

    def _role_targets(self) -> np.ndarray:
        """Each robot's role target (module docs, "Shaped reward"). The assignment is redone only when the
        set of open targets changes (a waypoint visited, a predator appearing or detected) and kept in
        between, so that a robot's target does not flip while robots move; the target points follow the
        predators. Active undetected predators come first, each to one robot, pairs in increasing distance
        (``greedy_assignment``, as the heuristic chases them); the other robots take distinct unvisited
        waypoints in increasing distance; a robot left over guards the nearest point of the herd's guard
        ring."""
        p = self.pasture
        pos, w = p.robot_pos, self.n_waypoints
        key = self._open.tobytes()
        if key != self._role_key:
            self._role_key = key
            self._role_index = np.full(self.n_robots, -1)  # into waypoints + predators; -1 = guard ring
            free = np.arange(self.n_robots)
            targets = np.concatenate([self.waypoints, p.predator_pos])
            for group in (np.flatnonzero(self.predators.active) + w, np.flatnonzero(~self.visited)):
                if not len(free) or not len(group):
                    continue
                pairs = greedy_assignment(length(pos[free][:, None, :] - targets[group][None, :, :]))
                rows = np.array([r for r, _ in pairs])
                self._role_index[free[rows]] = group[[c for _, c in pairs]]
                free = np.delete(free, rows)
        out = self.herd_centre + GUARD_RADIUS * unit(pos - self.herd_centre)
        has = self._role_index >= 0
        out[has] = np.concatenate([self.waypoints, p.predator_pos])[self._role_index[has]]
        return out

    def _potential(self) -> np.ndarray:
        d = length(self._role_targets() - self.pasture.robot_pos)
        return SHAPING_SCALE * (1.0 - np.minimum(d, self.world.size) / self.world.size)

    def _event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: PatrolEvents
    ) -> dict[str, np.ndarray]:
        m = self.n_robots
        return {
            "targets": TARGET_BONUS * (events.new_waypoints + events.new_detections),
            "success": team_value(m, SUCCESS_BONUS * self.succeeded),
            "failure": team_value(m, -FAILURE_PENALTY * self.failed),
        }

    def _task_observation(self, out: np.ndarray) -> None:
        p, size, w = self.pasture, self.world.size, self.n_waypoints
        m = self.n_robots
        waypoints = out[:, : 3 * w].reshape(m, w, 3)
        relative_slots_kernel(self.waypoints, p.robot_pos, self.visited, False, size, waypoints)
        predators = out[:, 3 * w :].reshape(m, self.n_predators, 3)
        relative_slots_kernel(p.predator_pos, p.robot_pos, self.predators.active, True, size, predators)

    # ---- role_hints="local" / "none" (module docs, "Entity observation")
    def _entity_blocks(self, local: bool) -> list[Block]:
        w, k = self.n_waypoints, self.n_predators
        blocks = [entity_block("waypoints", w), entity_block("predators", k)]
        mates = self.local_teammate_features
        local_blocks = [local_block("waypoints", w, mates), local_block("predators", k, mates)]
        return blocks + local_blocks if local else blocks

    def _entity_observation(self, views: dict[str, np.ndarray]) -> None:
        p, size, none = self.pasture, self.world.size, self._no_features
        entity_slots_kernel(
            p.robot_pos, self.waypoints, none[: self.n_waypoints], ~self.visited, False, False, size,
            views["waypoints"],
        )  # fmt: skip
        entity_slots_kernel(
            p.robot_pos, p.predator_pos, none[: self.n_predators], self.predators.active, False, False, size,
            views["predators"],
        )  # fmt: skip
        if "waypoints_local" in views:
            for name in ("waypoints", "predators"):
                write_local_features(views, name, features=self.obs_layout.block(f"{name}_local").features)

    def coordination_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The waypoints, then the predators, open as in eq. (8)'s ``U``: unvisited / active."""
        return np.concatenate([self.waypoints, self.pasture.predator_pos]), self._open

    def _free_potential(self) -> np.ndarray:
        """``Phi = COVER_SHAPING * (1 - cover)`` for every robot, ``cover`` the mean over all targets of the
        nearest robot's distance to an open one (0 for a done target) / size: eq. (8)'s distance to the
        open targets, taken by whichever robot is nearest (mpe2's ``simple_spread``)."""
        points, is_open = self.coordination_targets()
        if self.reward_mode == "difference":  # each robot's own share of that cover (coverage.py)
            share = marginal_cover(self.pasture.robot_pos, points, is_open, self.world.size)
            return COVER_SHAPING * self.n_robots * share
        cost = cover_cost(self.pasture.robot_pos, points, is_open, self.world.size)
        return team_value(self.n_robots, COVER_SHAPING * self.n_robots * (1.0 - cost))

    def _free_event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: PatrolEvents
    ) -> dict[str, np.ndarray]:
        """The shaped events are already the robots' own (waypoints reached, predators detected) and the
        team's (success, failure): no assignment in them."""
        return self._event_terms(command, step_length, events)
