"""Shared ParallelEnv base of the three ranch scenarios: arguments, spaces, the step pipeline, infos.

A scenario subclasses ``RanchParallelEnv[TaskEvents]`` and implements the hooks of
:class:`sb3_ranch.envs.core.scenario.ScenarioHooks` (landmarks, initial positions, task state, rewards, its
observation block and metrics); actions are decoded by :mod:`sb3_ranch.envs.core.actions`, the observation
rows and their shared part are :mod:`sb3_ranch.envs.core.observation`'s, and ``render()``, ``close()``,
``state()`` and ``scene()`` come from the mixin :mod:`sb3_ranch.envs.core.inspection`. Everything else
(physics, herd, predators, validation, the step pipeline, infos) lives here.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle, seeding
from pettingzoo import ParallelEnv

from sb3_ranch._validation import check_bool, is_integer
from sb3_ranch.envs.core.actions import decode_actions, robot_action_space
from sb3_ranch.envs.core.config import HerdConfig, PredatorConfig, WorldConfig, check_int, check_range
from sb3_ranch.envs.core.coverage import CoordinationTally
from sb3_ranch.envs.core.entity_view import body_state_dim
from sb3_ranch.envs.core.herd import Herd
from sb3_ranch.envs.core.hints import ENTITY_LEVELS, resolve_role_hints
from sb3_ranch.envs.core.inspection import EnvInspection
from sb3_ranch.envs.core.observation import ROLE_DIRECTION_DIM as ROLE_DIRECTION_DIM  # re-exported
from sb3_ranch.envs.core.observation import ROLE_OBS_DIM as ROLE_OBS_DIM  # re-exported
from sb3_ranch.envs.core.observation import ObservationRows
from sb3_ranch.envs.core.pasture import Pasture
from sb3_ranch.envs.core.predators import Predators
from sb3_ranch.envs.core.scenario import ScenarioHooks, TaskEvents, TermSums
from sb3_ranch.envs.core.step_kernels import robot_bookkeeping_kernel, robot_velocity_kernel
from sb3_ranch.envs.core.sums import numpy_column_means

RENDER_MODES = ("human", "rgb_array")
REWARD_MODES = ("paper", "shaped", "difference")
#: the reward modes with potential-based shaping (their shaping_gamma is used)
SHAPED_MODES = ("shaped", "difference")
SPEED_HISTORY = 64  # steps of robot speed kept for the speed-smoothness term
HEADING_MIN_SPEED = 0.1  # m/s: slower robots have no heading (the smoothness metric skips them)


def check_reset_arguments(seed: object, options: object) -> None:
    """Raise ``ValueError`` naming ``seed`` or ``options`` unless ``seed`` is ``None`` or an integer >= 0
    and ``options`` is ``None`` or a mapping (the ranch envs read no option; keys are ignored, as
    PettingZoo's API test expects of any env)."""
    if seed is not None and (not is_integer(seed) or seed < 0):
        raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
    if options is not None and not isinstance(options, Mapping):
        raise ValueError(f"options must be None or a dict, got {type(options).__name__}")


class RanchParallelEnv(EnvInspection, ParallelEnv, EzPickle, ScenarioHooks[TaskEvents]):
    """Base class; see a scenario (``patrol/env.py``, ``interception/env.py``, ``herding/env.py``) for docs.

    :param n_robots: number of robots (1-10)
    :param n_cattle: herd size (1-200)
    :param max_cycles: steps before truncation (1-100000)
    :param continuous_actions: ``Box(-1, 1, (2,))`` velocity commands instead of ``Discrete(9)``
    :param render_mode: ``None``, ``"human"`` or ``"rgb_array"``
    :param k_nearest: animals listed individually in each observation (1-50, capped by ``n_cattle``)
    :param world: pasture/physics parameters
    :param herd: cattle behaviour parameters
    :param predators: predator parameters (used by scenarios that have predators)
    :param decision_interval: control steps (of ``world.dt``) one action is held for (1-50); ``max_cycles``
        still counts control steps, so an episode keeps its simulated length (docs/environments.md)
    :param obs_agent_id: append a one-hot robot index to each observation (EPyMARL's ``obs_agent_id``)
    :param obs_role_target: alias of ``role_hints="target"``: append the robot's assigned target (relative
        position, distance) to each observation; the assignment is the scenario's ``_role_targets``
    :param obs_role_direction: with ``obs_role_target``, alias of ``role_hints="direction"``: also append the
        unit vector toward that target (near a target the relative position is a few hundredths of the input
        range, the unit vector is not)
    :param reward_mode: ``"paper"`` (the literal eq. (8)-(10) terms), ``"shaped"`` (the scenario's task
        events plus the potential-based shaping ``gamma * Phi(s') - Phi(s)``, Ng et al. 1999) or, at
        ``"local"`` / ``"none"``, ``"difference"`` (``"shaped"`` with each robot's cover potential its own
        share of the team's cover, :func:`~sb3_ranch.envs.core.coverage.marginal_cover`)
    :param shaping_gamma: the learner's discount per decision, used by the shaping of ``"shaped"`` and
        ``"difference"``
    :param role_hints: how much of the team's plan the env hands over (:mod:`sb3_ranch.envs.core.hints`):
        ``"direction"``, ``"target"``, ``"paper"`` (the paper's observation), ``"local"`` or ``"none"``; at
        ``"local"`` / ``"none"`` the observation is entity slots (:mod:`sb3_ranch.envs.core.entity_view`)
        and no joint assignment enters the observation, the reward or the termination
    :param local_teammate_features: at ``role_hints="local"``, include the features that compare the
        teammates' positions with the robot's own (``closer_teammates``, herding also ``left_teammates``);
        ``False`` drops them (an ablation: how much of the learned coordination they carry)
    :param common_reward: every robot receives the team reward, the sum of the robots' rewards (EPyMARL's
        ``common_reward`` with ``reward_scalarisation="sum"``); ``info["reward_terms"]`` keeps each robot's
        own terms. The joint env of VDN / QMIX sums the robots' rewards itself and refuses it
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": list(RENDER_MODES),
        "name": "ranch_base",
        "is_parallelizable": True,
        "render_fps": 5,  # real time: one frame per 0.2 s control step
    }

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
        **task_kwargs: Any,
    ) -> None:
        EzPickle.__init__(
            self, n_robots, n_cattle, max_cycles, continuous_actions, render_mode, k_nearest, world, herd,
            predators, decision_interval=decision_interval, obs_agent_id=obs_agent_id,
            obs_role_target=obs_role_target, obs_role_direction=obs_role_direction, reward_mode=reward_mode,
            shaping_gamma=shaping_gamma, role_hints=role_hints,
            local_teammate_features=local_teammate_features, common_reward=common_reward,
            **task_kwargs,
        )  # fmt: skip
        check_int("decision_interval", decision_interval, 1, 50)
        check_bool("obs_agent_id", obs_agent_id)
        check_bool("obs_role_target", obs_role_target)
        check_bool("obs_role_direction", obs_role_direction)
        self.role_hints = resolve_role_hints(role_hints, obs_role_target, obs_role_direction)
        self.assignment_free = self.role_hints in ENTITY_LEVELS
        check_bool("local_teammate_features", local_teammate_features)
        if not local_teammate_features and self.role_hints != "local":
            raise ValueError(
                f"local_teammate_features=False needs role_hints='local', got role_hints={self.role_hints!r}"
            )
        self.local_teammate_features = bool(local_teammate_features)
        check_bool("common_reward", common_reward)
        self.common_reward = common_reward
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"reward_mode must be one of {REWARD_MODES}, got {reward_mode!r}")
        if reward_mode == "difference" and not self.assignment_free:
            raise ValueError(
                f"reward_mode='difference' needs role_hints in {ENTITY_LEVELS}, got {self.role_hints!r}"
            )
        check_range("shaping_gamma", shaping_gamma, 0.0, 1.0)
        self.decision_interval, self.reward_mode, self.shaping_gamma = (
            decision_interval,
            reward_mode,
            float(shaping_gamma),
        )
        self.obs_agent_id = obs_agent_id
        check_int("n_robots", n_robots, 1, 10)
        check_int("n_cattle", n_cattle, 1, 200)
        check_int("max_cycles", max_cycles, 1, 100_000)
        check_int("k_nearest", k_nearest, 1, 50)
        check_bool("continuous_actions", continuous_actions)
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of None, {RENDER_MODES}, got {render_mode!r}")
        for name, value, cls in (
            ("world", world, WorldConfig),
            ("herd", herd, HerdConfig),
            ("predators", predators, PredatorConfig),
        ):
            if value is not None and not isinstance(value, cls):
                raise ValueError(f"{name} must be a {cls.__name__} or None, got {type(value).__name__}")
        self.n_robots, self.n_cattle, self.max_cycles = n_robots, n_cattle, max_cycles
        self.continuous_actions, self.render_mode = continuous_actions, render_mode
        self.k_nearest = min(k_nearest, n_cattle)
        self.world, self.herd_config = world or WorldConfig(), herd or HerdConfig()
        self.predator_config = predators or PredatorConfig()
        self._configure_task(**task_kwargs)
        self.possible_agents = [f"robot_{i}" for i in range(n_robots)]
        self._agent_index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        entity_blocks = self._entity_blocks(self.role_hints == "local") if self.assignment_free else None
        self._obs_rows = ObservationRows(
            n_robots, self.k_nearest, self.role_hints, obs_agent_id, self.task_obs_dim, entity_blocks
        )
        # the layout, read by the scenario hooks and the observation-reading controllers (envs/scripted.py):
        # the entity levels' named blocks, or the hinted levels' role target columns (None without one)
        self.obs_layout, self.role_columns = self._obs_rows.layout, self._obs_rows.role_columns
        obs_space = spaces.Box(-1.0, 1.0, (self._obs_rows.dim,), np.float32)
        state_dim = body_state_dim(n_robots, n_cattle, self.n_predators) + self.task_state_dim
        self.state_space = spaces.Box(-1.0, 1.0, (state_dim,), np.float32)
        self.observation_spaces = dict.fromkeys(self.possible_agents, obs_space)
        self.action_spaces = dict.fromkeys(self.possible_agents, robot_action_space(continuous_actions))
        self.np_random, self._np_random_seed = seeding.np_random(None)
        self.pasture: Pasture | None = None
        # bumped whenever the bodies move (reset, each control step, a teleport): per-state caches key on it
        self._state_version, self._centre_version = 0, -1
        # the last reset's / step's results in possible_agents order, for FlatConcatVecEnv (no dict round
        # trip): the observation rows (the returned dict's values are views of them), and (rewards,
        # terminated, truncated) of the last step, the same for every agent but the rewards
        self.flat_observations: np.ndarray | None = None
        self.flat_step: tuple[list[float], bool, bool] | None = None

    # ------------------------------------------------------------------ PettingZoo API
    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        check_reset_arguments(seed, options)
        if seed is not None:
            self.np_random, self._np_random_seed = seeding.np_random(seed)
        rng = self.np_random
        self.agents = self.possible_agents[:]
        self.steps = 0
        self._state_version += 1
        self._place_landmarks()
        robot_pos, cattle_pos = self._initial_positions()
        if self.pasture is None:
            self.pasture = Pasture(self.world, robot_pos, cattle_pos, self.n_predators)
        else:
            self.pasture.reset(robot_pos, cattle_pos)
        self.herd = Herd(self.herd_config, self.n_cattle, self.n_robots, rng)
        self.predators = Predators(self.predator_config, self.n_predators, self.world.size, rng)
        m = self.n_robots
        self.start_pos = self.pasture.robot_pos.copy()
        self.path_length = np.zeros(m)
        self.collisions = np.zeros(m, dtype=np.int64)
        self.prev_action = np.zeros((m, 2))
        self.heading_change = np.zeros(m)  # summed |change of heading| (rad) while moving
        self._heading = np.zeros(m)
        self._has_heading = np.zeros(m, dtype=bool)
        self.speed_history = np.zeros((SPEED_HISTORY, m))  # ring buffer of robot speeds, row = step % len
        self.trails: deque[np.ndarray] = deque(maxlen=300)
        self.succeeded = self.failed = False
        self._potential_now: np.ndarray | None = None  # Phi of the current state, kept between decisions
        self._coordination = CoordinationTally() if self.assignment_free else None
        self._reset_task()
        if self.render_mode is not None:
            self.trails.append(self.pasture.robot_pos.copy())
        obs = self._observations()
        return obs, {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents or self.pasture is None:
            raise RuntimeError("step() called on a finished episode: call reset() first")
        command = decode_actions(actions, self._agent_index, self.continuous_actions)
        shaped = self.reward_mode in SHAPED_MODES
        # the shaped reward of the entity levels uses no joint assignment (scenario docs)
        event_terms = self._free_event_terms if self.assignment_free else self._event_terms
        potential = self._free_potential if self.assignment_free else self._potential
        if shaped and self._potential_now is None:
            self._potential_now = potential()
        potential_before = self._potential_now
        if self._coordination is not None:  # the coordination metric: where the robots head this decision
            start = self.pasture.robot_pos.copy()
            points, is_open = (np.array(a) for a in self.coordination_targets())
        sums = TermSums()
        for _ in range(self.decision_interval):  # the action is held for decision_interval control steps
            step_length = self._advance(command)
            events = self._update_task()
            terms = (
                event_terms(command, step_length, events)
                if shaped
                else self._reward_terms(command, step_length, events)
            )
            self.prev_action = command
            sums.add(terms)
            if self.succeeded or self.failed or self.steps >= self.max_cycles:
                break
        done = self.succeeded or self.failed
        terms_lists = sums.lists()
        if shaped:
            # Ng et al. (1999): F = gamma * Phi(s') - Phi(s), Phi = 0 at a terminal state
            self._potential_now = None if done else potential()  # the next decision's Phi(s)
            potential_after = 0.0 if done else self._potential_now
            terms_lists["shaping"] = (self.shaping_gamma * potential_after - potential_before).tolist()
        total = [sum(column) for column in zip(*terms_lists.values(), strict=True)]
        if self.common_reward:  # the team reward for every robot: independent learners, one shared signal
            total = [sum(total)] * len(total)
        truncated = not done and self.steps >= self.max_cycles
        if self._coordination is not None:
            self._coordination.add(start, self.pasture.robot_pos, points, is_open)
        infos = self._infos(terms_lists, done or truncated)
        agents = self.agents
        obs = self._observations()
        self.flat_step = (total, done, truncated)
        rewards = dict(zip(agents, total, strict=True))
        terminations = dict.fromkeys(agents, done)
        truncations = dict.fromkeys(agents, truncated)
        if done or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminations, truncations, infos

    def _advance(self, command: np.ndarray) -> np.ndarray:
        """Move every body by one control step; return each robot's step length (m)."""
        p, w = self.pasture, self.world
        # the models write the velocities of the physics step into the pasture's next_* rows;
        # robots follow the command within robot_accel
        robot_velocity_kernel(command, p.robot_vel, w.robot_max_speed, w.robot_accel * w.dt, p.next_robot_vel)
        self.predators.spawn_due(self.time, p)
        runaway, runaway_dir = self._runaways()
        self.herd.velocities(
            p.cattle_pos, p.cattle_vel, p.robot_pos, self.np_random, runaway, runaway_dir, p.next_cattle_vel
        )
        self.predators.velocities(p.predator_pos, p.cattle_pos, p.next_predator_vel)
        prev_pos = p.robot_pos  # the pasture reads the new state into new arrays
        p.step()
        self.steps += 1
        self._state_version += 1
        step_length = np.empty(self.n_robots)
        # path smoothness: the turn of each moving robot since its last heading (a stop and a turn count
        # too) adds to heading_change (Figs. 4-6 of the paper compare path smoothness)
        robot_bookkeeping_kernel(
            prev_pos, p.robot_pos, p.robot_vel, np.arctan2(p.robot_vel[:, 1], p.robot_vel[:, 0]),
            p.step_collisions, HEADING_MIN_SPEED, self.path_length, self.collisions,
            self.speed_history[self.steps % SPEED_HISTORY], self._heading, self._has_heading,
            self.heading_change, step_length,
        )  # fmt: skip
        if self.render_mode is not None:
            self.trails.append(p.robot_pos.copy())
        return step_length

    def set_positions(
        self, robot_pos: np.ndarray | None = None, cattle_pos: np.ndarray | None = None
    ) -> None:
        """Teleport robots and/or animals after ``reset()`` (tests and scripted scenes)."""
        self.pasture.set_positions(robot_pos, cattle_pos)
        self._state_version += 1
        self._potential_now = None

    # ------------------------------------------------------------------ shared pieces
    @property
    def time(self) -> float:
        """Simulated seconds since reset."""
        return self.steps * self.world.dt

    @property
    def _time_left(self) -> float:
        """1 at reset, -1 at ``max_cycles`` (an observed feature)."""
        return 1.0 - 2.0 * self.steps / self.max_cycles

    @property
    def herd_centre(self) -> np.ndarray:
        """Centre of mass of the herd (cached per ``_state_version``)."""
        if self._centre_version != self._state_version:
            # = cattle_pos.mean(axis=0) in numpy's order, one compiled call (~3 us less per control step)
            self._centre = numpy_column_means(self.pasture.cattle_pos)
            self._centre_version = self._state_version
        return self._centre

    def _observations(self) -> dict[str, np.ndarray]:
        """The shared part (``core/observation.py``) and the scenario's (its hooks), clipped to [-1, 1]; the
        rows are kept as ``flat_observations`` and returned by agent."""
        p, rows, time_left = self.pasture, self._obs_rows, self._time_left
        if rows.layout is not None:
            self._entity_observation(rows.write_shared_blocks(p, self.herd_centre, time_left, self.world))
        else:
            out = rows.write_shared_columns(p, time_left, self.world)
            if self.task_obs_dim:
                self._task_observation(out[:, rows.task_columns])
            if rows.role_columns is not None:
                rows.write_role_targets(self._role_targets(), p.robot_pos, self.world.size)
        self.flat_observations = rows.clipped()
        return dict(zip(self.possible_agents, self.flat_observations, strict=True))

    def _infos(self, terms: dict[str, list[float]], episode_end: bool) -> dict[str, dict]:
        infos = {}
        metrics = self._episode_metrics() if episode_end else None
        for i, agent in enumerate(self.possible_agents):
            info: dict[str, Any] = {"reward_terms": {name: v[i] for name, v in terms.items()}}
            if metrics is not None:
                info.update(metrics)
                info["path_length"] = float(self.path_length[i])
                info["collisions"] = int(self.collisions[i])
            infos[agent] = info
        return infos

    def _episode_metrics(self) -> dict[str, Any]:
        return {
            "is_success": bool(self.succeeded),
            "completion_time": float(self.time),
            "team_path_length": float(self.path_length.mean()),
            "team_collisions": int(self.collisions.sum()),
            # path smoothness: the team's summed heading change per metre travelled (rad/m, lower is smoother)
            "heading_change_per_m": float(self.heading_change.sum() / max(self.path_length.sum(), 1e-9)),
            **self._task_metrics(),
            **(self._coordination.metrics() if self._coordination is not None else {}),
        }

    @property
    def complexity(self) -> float:
        """Scene complexity in [0, 1] that IDDQN's adaptive target update reads: ``L / (L + n_robots)`` with
        ``L`` the number of targets the team must serve at once (:meth:`_task_load`), so more targets per
        robot is a harder scene (docs/environments.md)."""
        load = float(self._task_load())
        return load / (load + self.n_robots)
