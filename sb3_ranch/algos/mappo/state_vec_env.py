"""MAPPO's vector env: one SB3 env per robot, each observing its own observation and the copy's state.

:class:`RobotStateVecEnv` turns a joint vector env (:class:`sb3_ranch.envs.joint.JointVecEnv`: one SB3
env per game copy) back into one SB3 env per robot, as ``make_vec_env`` lays them out (SB3 env ``i`` is
robot ``i % n_agents`` of copy ``i // n_agents``), but with ``Dict`` observations:

==================  =========================================================================
observation         ``Dict({"obs": Box(obs_dim), "state": Box(state_dim)})``: the robot's own
                    observation and its copy's global state (the joint env's ``"state"``)
action              the robot's own action space (``Discrete(n)`` or ``Box``)
reward              the copy's team reward (the sum over its robots), the same for each robot
done                the copy's episode ended
==================  =========================================================================

The state rides in the observation so that SB3's rollout buffer stores it beside the robot's
observation, and it is taken from the joint env, which returns the state at the episode's last step in
``terminal_observation`` too (PPO's value of a time-limit end needs it). A policy decides what reads the
state: :class:`~sb3_ranch.algos.mappo.policies.MAPPOPolicy` gives it to the value function only.
Every robot's info is its copy's info with ``terminal_observation`` replaced by the robot's own
(``{"obs": ..., "state": ...}``), so SB3's episode statistics count each episode once per robot, as under
``make_vec_env``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecMonitor
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from sb3_ranch.envs.joint import AGENTS_KEY, STATE_KEY, JointVecEnv, make_joint_vec_env
from sb3_ranch.envs.vector import ParallelCopiesVecEnv

__all__ = ["OBS_KEY", "RobotStateVecEnv", "make_robot_state_vec_env"]

#: the key of a robot's own observation
OBS_KEY = "obs"


class RobotStateVecEnv(ParallelCopiesVecEnv):
    """One SB3 env per robot of a joint vector env, observing ``{"obs": o_i, "state": s}`` (module docs).

    :param joint_env: the joint vector env (unwrapped: no ``VecMonitor``; monitor this env instead).
    """

    def __init__(self, joint_env: JointVecEnv) -> None:
        if not isinstance(joint_env, JointVecEnv):
            raise ValueError(
                f"joint_env: must be a JointVecEnv (not wrapped), got {type(joint_env).__name__}"
            )
        self.joint_env = joint_env
        self.parallel_envs = joint_env.parallel_envs
        self.n_copies, self.n_agents = joint_env.num_envs, joint_env.n_agents
        agents_space = joint_env.observation_space[AGENTS_KEY]
        robot_space = spaces.Box(agents_space.low[0], agents_space.high[0], dtype=agents_space.dtype)
        observation_space = spaces.Dict(
            {OBS_KEY: robot_space, STATE_KEY: joint_env.observation_space[STATE_KEY]}
        )
        joint_actions = joint_env.action_space
        if isinstance(joint_actions, spaces.MultiDiscrete):
            action_space: spaces.Space = spaces.Discrete(int(joint_actions.nvec[0]))
        else:
            action_space = spaces.Box(joint_actions.low[0], joint_actions.high[0], dtype=joint_actions.dtype)
        super().__init__(self.n_copies * self.n_agents, observation_space, action_space)

    def _split(self, joint_obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """``(n_copies, n_agents, ...)`` joint observations -> ``(n_copies * n_agents, ...)`` robot ones."""
        agents = joint_obs[AGENTS_KEY]
        return {
            OBS_KEY: agents.reshape(self.num_envs, *agents.shape[2:]),
            STATE_KEY: np.repeat(joint_obs[STATE_KEY], self.n_agents, axis=0),
        }

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed the joint env (copy ``c`` gets ``seed + c``); every robot of a copy reports its seed.

        :param seed: base seed; ``None`` draws one (SB3's behaviour).
        """
        copy_seeds = self.joint_env.seed(seed)
        return [copy_seeds[index // self.n_agents] for index in range(self.num_envs)]

    def reset(self) -> VecEnvObs:
        options = self._options[0]
        if any(robot_options != options for robot_options in self._options):
            raise ValueError("options: must be the same for every robot and env copy (one dict)")
        self.joint_env.set_options(options or None)
        self._reset_options()
        observations = self._split(self.joint_env.reset())  # type: ignore[arg-type]
        self.reset_infos = [self.joint_env.reset_infos[i // self.n_agents] for i in range(self.num_envs)]
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        joint_shape = (self.n_copies, self.n_agents, *self.action_space.shape)
        self.joint_env.step_async(np.asarray(actions).reshape(joint_shape))

    def step_wait(self) -> VecEnvStepReturn:
        joint_obs, rewards, dones, joint_infos = self.joint_env.step_wait()
        infos: list[dict[str, Any]] = []
        for index in range(self.num_envs):
            copy, robot = divmod(index, self.n_agents)
            info = dict(joint_infos[copy])
            if "terminal_observation" in info:
                terminal = info["terminal_observation"]
                info["terminal_observation"] = {
                    OBS_KEY: terminal[AGENTS_KEY][robot],
                    STATE_KEY: terminal[STATE_KEY],
                }
            infos.append(info)
        rewards, dones = np.repeat(rewards, self.n_agents), np.repeat(dones, self.n_agents)  # every robot's
        return self._split(joint_obs), rewards, dones, infos

    def close(self) -> None:
        self.joint_env.close()

    def _copy_of(self, index: int) -> int:
        return index // self.n_agents  # the robots of a copy are consecutive SB3 envs


def make_robot_state_vec_env(
    task: str, n_envs: int = 1, seed: int | None = None, monitor: bool = True, **env_kwargs: Any
) -> VecEnv:
    """One SB3 env per robot of ``n_envs`` copies of a multi-robot env, observing its own observation and
    the copy's global state, rewarded with the team reward (module docs).

    :param task: a task name or a ``ParallelEnv`` factory, as for
        :func:`~sb3_ranch.envs.joint.make_joint_vec_env`.
    :param n_envs: number of env copies (>= 1); one ``step`` is ``n_envs * n_agents`` SB3 timesteps.
    :param seed: seed of the first reset (copy ``c`` gets ``seed + c``); ``None`` leaves it to SB3.
    :param monitor: wrap in SB3's ``VecMonitor`` (episode return = team return).
    :param env_kwargs: passed to the env constructor.
    """
    joint_env = make_joint_vec_env(task, n_envs=n_envs, seed=None, monitor=False, **env_kwargs)
    vec_env: VecEnv = RobotStateVecEnv(joint_env)  # type: ignore[arg-type]
    if monitor:
        episode_keys = ("team_return", "is_success") if isinstance(task, str) else ("team_return",)
        vec_env = VecMonitor(vec_env, info_keywords=episode_keys)
    if seed is not None:
        vec_env.seed(seed)
    return vec_env
