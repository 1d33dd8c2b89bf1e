"""Joint vector envs for centralised training: one SB3 env per game copy, its robots kept together.

``make_vec_env`` (:mod:`sb3_ranch.envs.vector`) makes every robot its own SB3 env, so a replay buffer
row is one robot's transition. Value-decomposition learners (VDN, QMIX) need the *joint* transition of a
copy: every robot's observation and action, the team reward, and the global state. ``make_joint_vec_env``
gives an SB3 ``VecEnv`` with one env per copy of any PettingZoo ``ParallelEnv`` whose agents all have the
same spaces (the ranch tasks, mpe2's ``simple_spread_v4``, ...):

==================  =========================================================================
observation         ``Dict({"agents": Box(n_agents, obs_dim), "state": Box(state_dim)})``: the
                    robots' observations stacked in ``possible_agents`` order, and the global state
action              ``MultiDiscrete([n_actions] * n_agents)``: column ``i`` is robot ``i``'s action;
                    for ``Box`` agent actions (``continuous_actions=True``) ``Box(n_agents, *shape)``,
                    row ``i`` robot ``i``'s action
reward              the team reward: the *sum* over robots of their rewards (``float32``)
done                the copy's episode ended (every robot must end at the same step)
==================  =========================================================================

**Global state.** ``env.state()`` (PettingZoo's ``ParallelEnv.state``) with ``env.state_space`` when the
env defines it, else a ``Box`` of the shape ``state()`` returns. An env whose ``state()`` raises
``NotImplementedError`` (PettingZoo's default) gets the concatenation of the robots' observations
instead, with a ``UserWarning``; :attr:`JointVecEnv.state_source` says which one is used. The state is an
observation key (not an info entry) so that SB3's own ``DictReplayBuffer`` stores it with the rest of the
transition, and SB3's terminal-observation handling gives the state at the episode's last step too.

**Timesteps.** One ``step`` is ``n_envs`` SB3 timesteps: a timestep is one joint transition (one game
step of one copy), not one robot decision as under ``make_vec_env``.

**Infos.** One dict per copy. At an episode end it has ``terminal_observation`` (the last joint
observation, SB3's key), ``TimeLimit.truncated`` (no robot terminated: a time-limit end, bootstrapped),
``team_return`` (the episode's summed team reward) and the robots' own end-of-episode infos merged: a key
every robot reports with one value keeps that value (``is_success``, the ranch tasks' team metrics), a
number that differs between robots becomes their mean (``path_length``); the unmerged dicts are under
``agent_infos``. Seeding follows SB3: :meth:`JointVecEnv.seed` stores the seeds for the next reset and copy
``c`` gets ``seed + c``; the automatic resets continue each copy's own ``np_random``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from numbers import Number
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from stable_baselines3.common.vec_env import VecEnv, VecMonitor
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from sb3_ranch._validation import is_bool, is_integer
from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.vector import ParallelCopiesVecEnv

__all__ = ["JointVecEnv", "make_joint_vec_env", "merge_agent_infos"]

ParallelEnvFactory = Callable[..., ParallelEnv]
#: the keys of the joint observation
AGENTS_KEY, STATE_KEY = "agents", "state"


def merge_agent_infos(agent_infos: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One info for the team from every robot's info: a key all robots report keeps its value if they
    agree, becomes the mean if it is a number on which they differ, and is left out otherwise.

    :param agent_infos: the robots' infos, in agent order.
    :return: the merged info (a new dict).
    """
    if not agent_infos:
        return {}
    merged: dict[str, Any] = {}
    shared = set(agent_infos[0]).intersection(*agent_infos[1:])
    for key in (key for key in agent_infos[0] if key in shared):
        values = [info[key] for info in agent_infos]
        if all(_same(value, values[0]) for value in values[1:]):
            merged[key] = values[0]
        elif all(isinstance(value, Number) and not isinstance(value, bool) for value in values):
            merged[key] = float(np.mean(values))
    return merged


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(np.array_equal(a, b)) if isinstance(a, np.ndarray) else bool(a == b)
    except (TypeError, ValueError):  # values without a truth value for == (nested arrays)
        return False


def _homogeneous_spaces(env: ParallelEnv) -> tuple[spaces.Box, spaces.Discrete | spaces.Box]:
    """The one observation ``Box`` and ``Discrete`` or ``Box`` action space every agent shares (else
    ValueError)."""
    agents = list(env.possible_agents)
    obs_space, action_space = env.observation_space(agents[0]), env.action_space(agents[0])
    if any(env.observation_space(a) != obs_space or env.action_space(a) != action_space for a in agents):
        raise ValueError("env: every agent must have the same observation and action space")
    if not isinstance(obs_space, spaces.Box) or not isinstance(action_space, spaces.Discrete | spaces.Box):
        raise ValueError(
            "env: agents need Box observations and Discrete or Box actions, got "
            f"{obs_space} and {action_space}"
        )
    return obs_space, action_space


class JointVecEnv(ParallelCopiesVecEnv):
    """SB3 ``VecEnv`` with one env per copy of a ``ParallelEnv``: joint observations, actions and the
    team reward (module docs).

    :param parallel_envs: the copies (the same env class and arguments), each stepped in this process.
    """

    def __init__(self, parallel_envs: Sequence[ParallelEnv]) -> None:
        if not parallel_envs:
            raise ValueError("parallel_envs: at least one env copy is needed")
        self.parallel_envs = list(parallel_envs)
        first = self.parallel_envs[0]
        if getattr(first.unwrapped, "common_reward", False):  # the team reward would be counted n times
            raise ValueError("common_reward=True: the joint env sums the robots' rewards itself")
        self.possible_agents = list(first.possible_agents)
        self.n_agents = len(self.possible_agents)
        agent_obs_space, agent_action_space = _homogeneous_spaces(first)
        self._agent_obs_space = agent_obs_space
        state_space, self.state_source = self._state_space(first, agent_obs_space)
        observation_space = spaces.Dict(
            {
                AGENTS_KEY: spaces.Box(
                    np.broadcast_to(agent_obs_space.low, (self.n_agents, *agent_obs_space.shape)),
                    np.broadcast_to(agent_obs_space.high, (self.n_agents, *agent_obs_space.shape)),
                    dtype=agent_obs_space.dtype,
                ),
                STATE_KEY: state_space,
            }
        )
        self._agent_action_space = agent_action_space
        action_space = self._joint_action_space(agent_action_space)
        self._episode_rewards = np.zeros(len(self.parallel_envs), dtype=np.float64)
        self._actions: np.ndarray | None = None
        super().__init__(len(self.parallel_envs), observation_space, action_space)

    def _joint_action_space(self, agent_space: spaces.Discrete | spaces.Box) -> spaces.Space:
        """``MultiDiscrete`` of the robots' discrete actions, or the ``Box`` of their stacked actions."""
        if isinstance(agent_space, spaces.Discrete):
            return spaces.MultiDiscrete([int(agent_space.n)] * self.n_agents)
        shape = (self.n_agents, *agent_space.shape)
        low, high = np.broadcast_to(agent_space.low, shape), np.broadcast_to(agent_space.high, shape)
        return spaces.Box(low, high, dtype=agent_space.dtype)

    def _state_space(self, env: ParallelEnv, agent_obs_space: spaces.Box) -> tuple[spaces.Box, str]:
        """The global state's space and where the state comes from (``"state()"`` or the fallback)."""
        env.reset(seed=0)  # a state needs a reset; every later reset reseeds the copy
        try:
            state = np.asarray(env.state())
        except NotImplementedError:
            warnings.warn(
                f"{type(env.unwrapped).__name__} has no state(): the global state is the concatenation "
                "of the robots' observations",
                stacklevel=3,
            )
            size = self.n_agents * int(np.prod(agent_obs_space.shape))
            return spaces.Box(-np.inf, np.inf, (size,), dtype=agent_obs_space.dtype), "observations"
        space = getattr(env, "state_space", None)
        if not isinstance(space, spaces.Box) or space.shape != state.shape:
            space = spaces.Box(-np.inf, np.inf, state.shape, dtype=np.float32)
        return space, "state()"

    def reset(self) -> VecEnvObs:
        observations = self._empty_observations()
        self.reset_infos = []
        for copy, env in enumerate(self.parallel_envs):
            obs, infos = env.reset(seed=self._seeds[copy], options=self._options[copy] or None)
            self._write(observations, copy, env, obs)
            self.reset_infos.append({"agent_infos": [infos.get(a, {}) for a in self.possible_agents]})
        self._episode_rewards[:] = 0.0
        self._reset_seeds()
        self._reset_options()
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(
            self.num_envs, self.n_agents, *self._agent_action_space.shape
        )

    def step_wait(self) -> VecEnvStepReturn:
        observations = self._empty_observations()
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = []
        for copy, env in enumerate(self.parallel_envs):
            actions = {
                agent: self._agent_action(a)
                for agent, a in zip(self.possible_agents, self._actions[copy], strict=True)
            }
            obs, agent_rewards, terminations, truncations, agent_infos = env.step(actions)
            # the team reward: the sum over robots, added in float32 as the robots' rewards are stored
            rewards[copy] = np.sum(np.asarray([agent_rewards[a] for a in self.possible_agents], np.float32))
            self._write(observations, copy, env, obs)
            ordered_infos = [agent_infos.get(a, {}) for a in self.possible_agents]
            ended = [terminations[a] or truncations[a] for a in self.possible_agents]
            if any(ended) and not all(ended):
                raise RuntimeError(
                    "an env copy ended the episode for some robots only; joint training needs every robot "
                    "to stay in `agents` until the whole episode ends"
                )
            self._episode_rewards[copy] += rewards[copy]
            if not all(ended):
                infos.append({"agent_infos": ordered_infos})
                continue
            dones[copy] = True
            infos.append(self._end_episode(copy, env, observations, ordered_infos, terminations))
        return observations, rewards, dones, infos

    def _agent_action(self, action: np.ndarray) -> int | np.ndarray:
        """One robot's action as its env takes it: an ``int``, or an array of the ``Box``'s dtype."""
        if isinstance(self._agent_action_space, spaces.Discrete):
            return int(action)
        return np.asarray(action, dtype=self._agent_action_space.dtype)

    def _end_episode(
        self,
        copy: int,
        env: ParallelEnv,
        observations: dict[str, np.ndarray],
        agent_infos: list[dict[str, Any]],
        terminations: dict[str, bool],
    ) -> dict[str, Any]:
        """The info of a copy whose episode ended; resets the copy and writes its first observation."""
        info = merge_agent_infos(agent_infos)
        info["agent_infos"] = agent_infos
        info["terminal_observation"] = {key: value[copy].copy() for key, value in observations.items()}
        # SB3's rule `truncated and not terminated`; at an episode end that is `not terminated`
        info["TimeLimit.truncated"] = not any(terminations[a] for a in self.possible_agents)
        info["team_return"] = float(self._episode_rewards[copy])
        self._episode_rewards[copy] = 0.0
        obs, _ = env.reset()
        self._write(observations, copy, env, obs)
        return info

    def _empty_observations(self) -> dict[str, np.ndarray]:
        return {
            key: np.zeros((self.num_envs, *space.shape), space.dtype) for key, space in self._obs_spaces()
        }

    def _obs_spaces(self) -> list[tuple[str, spaces.Space]]:
        return list(self.observation_space.spaces.items())

    def _write(self, out: dict[str, np.ndarray], copy: int, env: ParallelEnv, obs: dict[str, Any]) -> None:
        """Write copy ``copy``'s robots' observations and its global state into row ``copy`` of ``out``."""
        for index, agent in enumerate(self.possible_agents):
            if agent not in obs:
                raise RuntimeError(f"agent {agent!r} has no observation: agent death is not supported")
            out[AGENTS_KEY][copy, index] = obs[agent]
        if self.state_source == "state()":
            out[STATE_KEY][copy] = env.state()
        else:
            out[STATE_KEY][copy] = out[AGENTS_KEY][copy].reshape(-1)

    def close(self) -> None:
        for env in self.parallel_envs:
            env.close()

    def _copy_of(self, index: int) -> int:
        return index  # one SB3 env per copy


def make_joint_vec_env(
    task: str | ParallelEnvFactory,
    n_envs: int = 1,
    seed: int | None = None,
    monitor: bool = True,
    **env_kwargs: Any,
) -> VecEnv:
    """Build the joint SB3 ``VecEnv`` of ``n_envs`` copies of a multi-robot env (module docs).

    :param task: one of ``sb3_ranch.envs.TASKS`` (built with ``make_parallel_env``), or a callable
        returning a ``ParallelEnv`` with homogeneous agents (discrete or ``Box`` actions) (e.g. mpe2's
        ``simple_spread_v4.parallel_env``), called as ``task(**env_kwargs)``.
    :param n_envs: number of env copies (>= 1); one ``step`` is ``n_envs`` SB3 timesteps.
    :param seed: seed of the first reset (copy ``c`` gets ``seed + c``); ``None`` leaves it to SB3.
    :param monitor: wrap in SB3's ``VecMonitor`` (episode return = team return; ``team_return`` and, for
        the ranch tasks, ``is_success`` reach the logger).
    :param env_kwargs: passed to the env constructor.
    :return: the joint vector env.
    """
    if not (isinstance(task, str) or callable(task)):
        raise ValueError(f"task: must be a task name or a ParallelEnv factory, got {task!r}")
    if not is_integer(n_envs) or n_envs < 1:
        raise ValueError(f"n_envs: must be an integer >= 1, got {n_envs!r}")
    if seed is not None and (not is_integer(seed) or seed < 0):
        raise ValueError(f"seed: must be None or an integer >= 0, got {seed!r}")
    if not is_bool(monitor):
        raise ValueError(f"monitor: must be True or False, got {monitor!r}")
    copies = [_build(task, env_kwargs) for _ in range(n_envs)]
    vec_env: VecEnv = JointVecEnv(copies)
    if monitor:
        episode_keys = ("team_return", "is_success") if isinstance(task, str) else ("team_return",)
        vec_env = VecMonitor(vec_env, info_keywords=episode_keys)
    if seed is not None:
        vec_env.seed(seed)
    return vec_env


def _build(task: str | ParallelEnvFactory, env_kwargs: dict[str, Any]) -> ParallelEnv:
    env = make_parallel_env(task, **env_kwargs) if isinstance(task, str) else task(**env_kwargs)
    if not isinstance(env, ParallelEnv):
        raise ValueError(f"task: the factory must return a pettingzoo ParallelEnv, got {type(env)}")
    return env
