"""Policies of :class:`~sb3_ranch.algos.vdn.VDN`: one agent Q-network shared by every robot, and a mixer.

The joint observation is ``{"agents": (n_agents, obs_dim), "state": (state_dim,)}``
(:mod:`sb3_ranch.envs.joint`). :class:`AgentQNetwork` maps each robot's own observation (plus its one-hot
index, ``agent_id=True``) to that robot's Q-values ``Q_i(o_i, .)``; the same weights serve every robot
(parameter sharing). A mixer turns the chosen robots' Q-values into the team's ``Q_tot``: VDN's
:class:`VDNMixer` sums them (Sunehag et al. 2018), QMIX's mixer (:mod:`sb3_ranch.algos.qmix.policies`) is
a monotonic network conditioned on the state. :class:`JointQNetwork` holds both, so the target network
is one module and SB3's Polyak update, ``state_dict`` and optimizer see agent network and mixer alike.

Execution is decentralised: :meth:`JointQPolicy.predict` picks every robot's greedy action from its own
Q-values only, and accepts the robots' observations without a state (an ``(n_agents, obs_dim)`` array, or
``(n_envs, n_agents, obs_dim)``), as the evaluation loop passes them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_ranch.envs.joint import AGENTS_KEY, STATE_KEY

__all__ = [
    "AgentQNetwork",
    "JointQNetwork",
    "JointQPolicy",
    "MultiInputPolicy",
    "VDNMixer",
    "robot_extractor",
    "robot_features",
    "robot_features_dim",
    "robot_observation_batch",
]


class AgentQNetwork(nn.Module):
    """Every robot's Q-values from its own observation, one MLP shared by all robots.

    :param obs_dim: size of one robot's (flattened) observation.
    :param n_agents: robots per team.
    :param n_actions: actions per robot.
    :param net_arch: hidden layer sizes.
    :param activation_fn: activation between layers.
    :param agent_id: append the robot's one-hot index to its observation (robots can then act
        differently on the same observation).
    :param features_extractor: an SB3 features extractor applied to each robot's flattened observation
        before the MLP (``None``: the observation itself), e.g.
        :class:`~sb3_ranch.algos.entity_features.EntityPolarExtractor`.
    """

    def __init__(
        self,
        obs_dim: int,
        n_agents: int,
        n_actions: int,
        net_arch: list[int],
        activation_fn: type[nn.Module] = nn.ReLU,
        agent_id: bool = True,
        features_extractor: BaseFeaturesExtractor | None = None,
    ) -> None:
        super().__init__()
        self.n_agents, self.n_actions, self.agent_id = n_agents, n_actions, agent_id
        self.features_extractor = features_extractor
        in_dim = robot_features_dim(obs_dim, features_extractor)
        self.mlp = nn.Sequential(
            *create_mlp(in_dim + n_agents * agent_id, n_actions, net_arch, activation_fn)
        )
        self.register_buffer("agent_ids", th.eye(n_agents), persistent=False)

    def forward(self, agent_obs: th.Tensor) -> th.Tensor:
        """``Q_i(o_i, .)`` for every robot: ``(batch, n_agents, n_actions)``.

        :param agent_obs: the robots' observations, ``(batch, n_agents, ...)``.
        """
        features = robot_features(agent_obs, self.features_extractor)
        return self.mlp(with_robot_index(features, self.agent_ids if self.agent_id else None))


class VDNMixer(nn.Module):
    """VDN's mixer: ``Q_tot = sum_i Q_i`` (Sunehag et al. 2018); the state is not used."""

    def forward(self, agent_qs: th.Tensor, state: th.Tensor) -> th.Tensor:
        """``(batch, 1)`` team values.

        :param agent_qs: the robots' chosen Q-values, ``(batch, n_agents)``.
        :param state: the global state, ``(batch, state_dim)`` (unused).
        """
        return agent_qs.sum(dim=1, keepdim=True)


class JointQNetwork(nn.Module):
    """The agent network and the mixer as one module (online or target).

    :param agent: the shared agent Q-network.
    :param mixer: ``mixer(agent_qs (batch, n_agents), state (batch, state_dim)) -> (batch, 1)``.
    """

    def __init__(self, agent: AgentQNetwork, mixer: nn.Module) -> None:
        super().__init__()
        self.agent, self.mixer = agent, mixer

    def forward(self, obs: PyTorchObs) -> th.Tensor:
        """Every robot's Q-values, ``(batch, n_agents, n_actions)``.

        :param obs: the joint observation (only ``obs["agents"]`` is read).
        """
        return self.agent(obs[AGENTS_KEY])

    def q_tot(self, obs: PyTorchObs, actions: th.Tensor) -> th.Tensor:
        """``Q_tot(s, a)``, ``(batch, 1)``: the mixer over the robots' Q-values of ``actions``.

        :param obs: the joint observation.
        :param actions: every robot's action, ``(batch, n_agents)``.
        """
        chosen = th.gather(self(obs), dim=2, index=actions.long().unsqueeze(2)).squeeze(2)
        return self.mixer(chosen, obs[STATE_KEY].float())


class JointQPolicy(BasePolicy):
    """Shared agent Q-network plus a mixer, for joint observations (module docs); online and target copies.

    :param observation_space: ``Dict`` with ``"agents"`` (``Box(n_agents, ...)``) and ``"state"`` (``Box``).
    :param action_space: ``MultiDiscrete([n_actions] * n_agents)``.
    :param lr_schedule: learning rate schedule.
    :param net_arch: hidden layer sizes of the agent network (default ``[64, 64]``).
    :param activation_fn: activation of the agent network.
    :param agent_id: append each robot's one-hot index to its observation.
    :param optimizer_class: optimizer (default Adam).
    :param optimizer_kwargs: optimizer arguments besides the learning rate.
    :param features_extractor_class: features extractor of the agent network, built on one robot's
        observation space (``None``: the observation itself).
    :param features_extractor_kwargs: its keyword arguments.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.MultiDiscrete,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        agent_id: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=False,
        )
        check_joint_spaces(observation_space, action_space)
        self.net_arch = [64, 64] if net_arch is None else list(net_arch)
        self.activation_fn, self.agent_id = activation_fn, agent_id
        self.features_extractor_class = features_extractor_class
        self.features_extractor_kwargs = dict(features_extractor_kwargs or {})
        agents_space = observation_space[AGENTS_KEY]
        self.n_agents = agents_space.shape[0]
        self.n_actions = int(action_space.nvec[0])
        self.obs_dim = int(np.prod(agents_space.shape[1:]))
        self.state_dim = int(np.prod(observation_space[STATE_KEY].shape))
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        self.q_net = self.make_q_net()
        self.q_net_target = self.make_q_net()
        self.q_net_target.load_state_dict(self.q_net.state_dict())
        self.q_net_target.train(False)
        self.optimizer = self.optimizer_class(
            self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def make_mixer(self) -> nn.Module:
        """The mixer of this policy: VDN's sum."""
        return VDNMixer()

    def make_q_net(self) -> JointQNetwork:
        """A fresh agent network and mixer."""
        extractor = robot_extractor(
            self.observation_space, self.features_extractor_class, self.features_extractor_kwargs
        )
        agent = AgentQNetwork(
            self.obs_dim,
            self.n_agents,
            self.n_actions,
            self.net_arch,
            self.activation_fn,
            self.agent_id,
            extractor,
        )
        return JointQNetwork(agent, self.make_mixer()).to(self.device)

    def forward(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        """Every robot's greedy action on its own Q-values, ``(batch, n_agents)``."""
        agent_obs = observation[AGENTS_KEY] if isinstance(observation, dict) else observation
        return self.q_net.agent(agent_obs).argmax(dim=2)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Greedy actions of every robot from its own observation (decentralised execution).

        :param observation: a joint observation (dict, as the env returns it) or the robots' observations
            alone: ``(n_agents, obs_dim)`` for one team, ``(n_envs, n_agents, obs_dim)`` for several.
        :param state: unused (no recurrent state).
        :param episode_start: unused.
        :param deterministic: unused here: exploration is the algorithm's (epsilon-greedy per robot).
        :return: actions ``(n_agents,)`` or ``(n_envs, n_agents)``, and ``state``.
        """
        batch, single = robot_observation_batch(observation, self.observation_space[AGENTS_KEY])
        self.set_training_mode(False)
        with th.no_grad():
            actions = self._predict(th.as_tensor(batch, device=self.device)).cpu().numpy()
        return (actions[0] if single else actions), state

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            lr_schedule=self._dummy_schedule,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            agent_id=self.agent_id,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
        )
        data.pop("normalize_images", None)
        return data

    def set_training_mode(self, mode: bool) -> None:
        """Training or evaluation mode of the online network (the target stays in evaluation mode).

        :param mode: True for training mode.
        """
        self.q_net.train(mode)
        self.training = mode


def with_robot_index(agent_obs: th.Tensor, agent_ids: th.Tensor | None) -> th.Tensor:
    """The robots' flattened observations ``(batch, n_agents, obs)``, each followed by its robot's one-hot
    index (a row of ``agent_ids``, ``(n_agents, n_agents)``) unless ``agent_ids`` is ``None``: the input of
    a network shared by the robots.
    """
    inputs = agent_obs.flatten(start_dim=2).float()
    if agent_ids is None:
        return inputs
    return th.cat([inputs, agent_ids.expand(inputs.shape[0], -1, -1)], dim=2)


def robot_extractor(
    observation_space: spaces.Dict,
    extractor_class: type[BaseFeaturesExtractor] | None,
    extractor_kwargs: dict[str, Any],
) -> BaseFeaturesExtractor | None:
    """A features extractor built on one robot's observation space (a row of the joint ``"agents"``
    entry, flattened), or ``None`` without a class."""
    if extractor_class is None:
        return None
    agents = observation_space[AGENTS_KEY]
    robot_space = spaces.Box(agents.low[0].ravel(), agents.high[0].ravel(), dtype=agents.dtype)
    return extractor_class(robot_space, **extractor_kwargs)


def robot_features_dim(obs_dim: int, extractor: BaseFeaturesExtractor | None) -> int:
    """Size of one robot's input after :func:`robot_features`: the extractor's, else the observation's."""
    return obs_dim if extractor is None else extractor.features_dim


def robot_features(agent_obs: th.Tensor, extractor: BaseFeaturesExtractor | None) -> th.Tensor:
    """The robots' observations ``(batch, n_agents, ...)`` through ``extractor``, one robot per row,
    as ``(batch, n_agents, features_dim)``; unchanged without an extractor."""
    if extractor is None:
        return agent_obs
    batch, n_agents = agent_obs.shape[:2]
    rows = agent_obs.flatten(start_dim=2).float().reshape(batch * n_agents, -1)
    return extractor(rows).reshape(batch, n_agents, -1)


def robot_observation_batch(
    observation: np.ndarray | dict[str, np.ndarray], agents_space: spaces.Box
) -> tuple[np.ndarray, bool]:
    """The robots' observations as a batch of teams, ``(n_envs, n_agents, ...)``, and whether one team
    was passed (decentralised execution reads nothing else of a joint observation).

    :param observation: a joint observation (its ``"agents"`` is read) or the robots' observations alone:
        ``(n_agents, ...)`` for one team, ``(n_envs, n_agents, ...)`` for several.
    :param agents_space: the joint observation space's ``"agents"`` entry.
    :raises ValueError: for any other shape.
    """
    agent_obs = np.asarray(
        observation[AGENTS_KEY] if isinstance(observation, dict) else observation, dtype=agents_space.dtype
    )
    single = agent_obs.shape == agents_space.shape
    if not single and agent_obs.shape[1:] != agents_space.shape:
        raise ValueError(
            f"observation: expected the robots' observations of shape {agents_space.shape} or "
            f"(n_envs, *{agents_space.shape}), got {agent_obs.shape}"
        )
    return agent_obs.reshape(-1, *agents_space.shape), single


def check_joint_spaces(observation_space: spaces.Space, action_space: spaces.Space) -> None:
    """ValueError unless the spaces are a joint env's (:mod:`sb3_ranch.envs.joint`).

    :param observation_space: must be ``Dict`` with a ``Box`` ``"agents"`` of shape ``(n_agents, ...)``
        and a ``Box`` ``"state"``.
    :param action_space: must be ``MultiDiscrete`` with ``n_agents`` equal entries.
    """
    if not (
        isinstance(observation_space, spaces.Dict)
        and isinstance(observation_space.spaces.get(AGENTS_KEY), spaces.Box)
        and isinstance(observation_space.spaces.get(STATE_KEY), spaces.Box)
        and len(observation_space[AGENTS_KEY].shape) >= 2
    ):
        raise ValueError(
            "observation_space: must be Dict({'agents': Box(n_agents, ...), 'state': Box}), the joint env of "
            f"sb3_ranch.envs.joint.make_joint_vec_env; got {observation_space}"
        )
    n_agents = observation_space[AGENTS_KEY].shape[0]
    if not (
        isinstance(action_space, spaces.MultiDiscrete)
        and action_space.nvec.shape == (n_agents,)
        and np.all(action_space.nvec == action_space.nvec[0])
    ):
        raise ValueError(
            f"action_space: must be MultiDiscrete([n_actions] * {n_agents}) (one entry per robot), got "
            f"{action_space}"
        )


MultiInputPolicy = JointQPolicy
