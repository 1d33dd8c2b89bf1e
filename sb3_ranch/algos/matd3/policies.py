"""Policies of :class:`~sb3_ranch.algos.matd3.MATD3`: a shared decentralised actor and centralised critics.

The joint observation is ``{"agents": (n_agents, obs_dim), "state": (state_dim,)}`` and the joint action
``Box(n_agents, action_dim)`` (:mod:`sb3_ranch.envs.joint` with ``continuous_actions=True``).
:class:`SharedActor` maps each robot's own observation (plus its one-hot index, ``agent_id=True``) to that
robot's action ``mu(o_i)`` in ``[-1, 1]``; the same weights serve every robot (parameter sharing).
:class:`CentralisedCritic` holds the twin critics ``Q_1, Q_2``; each reads the copy's *joint* input
``x``, chosen by ``critic_input`` (:data:`CRITIC_INPUT_KEYS`):

============================  ====================================================================
``critic_input``              ``x``
============================  ====================================================================
``"observations"``            ``(o_1, ..., o_n, a_1, ..., a_n)``: every robot's observation, then
                              every robot's action, in agent order (MADDPG's ``Q(x, a_1, ..., a_n)``;
                              the default; the global ``"state"`` is not read)
``"state"``                   ``(s, a_1, ..., a_n)``: the copy's global state ``s`` (the joint env's
                              ``"state"``, i.e. the env's ``state()``) in place of the observations
``"state_and_observations"``  ``(o_1, ..., o_n, s, a_1, ..., a_n)``: both
============================  ====================================================================

With the team reward every robot has the same action value, so one pair of critics serves all robots.

Execution is decentralised: :meth:`MATD3Policy.predict` gives every robot its action from its own
observation only, and accepts the robots' observations without a state (an ``(n_agents, obs_dim)`` array,
or ``(n_envs, n_agents, obs_dim)``), as the evaluation loop passes them.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp, get_actor_critic_arch
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_ranch.algos.vdn.policies import (
    robot_extractor,
    robot_features,
    robot_features_dim,
    robot_observation_batch,
    with_robot_index,
)
from sb3_ranch.envs.joint import AGENTS_KEY, STATE_KEY

__all__ = [
    "CRITIC_INPUT_KEYS",
    "CentralisedCritic",
    "CriticInput",
    "MATD3Policy",
    "MultiInputPolicy",
    "SharedActor",
    "check_critic_input",
]

#: what the centralised critics read besides every robot's action (module docs)
CriticInput = Literal["observations", "state", "state_and_observations"]
#: the joint-observation keys each critic input reads, in the order they enter ``x``
CRITIC_INPUT_KEYS: dict[str, tuple[str, ...]] = {
    "observations": (AGENTS_KEY,),
    "state": (STATE_KEY,),
    "state_and_observations": (AGENTS_KEY, STATE_KEY),
}


def check_critic_input(critic_input: object) -> tuple[str, ...]:
    """The joint-observation keys ``critic_input`` reads (ValueError for any other value).

    :param critic_input: one of ``"observations"``, ``"state"``, ``"state_and_observations"``.
    """
    if not isinstance(critic_input, str) or critic_input not in CRITIC_INPUT_KEYS:
        raise ValueError(f"critic_input: must be one of {', '.join(CRITIC_INPUT_KEYS)}, got {critic_input!r}")
    return CRITIC_INPUT_KEYS[critic_input]


class SharedActor(nn.Module):
    """Every robot's action ``mu(o_i)`` in ``[-1, 1]`` from its own observation, one MLP for all robots.

    :param obs_dim: size of one robot's (flattened) observation.
    :param n_agents: robots per team.
    :param action_dim: size of one robot's action.
    :param net_arch: hidden layer sizes.
    :param activation_fn: activation between layers.
    :param agent_id: append the robot's one-hot index to its observation.
    :param features_extractor: applied to each robot's observation before the MLP (``None``: none).
    """

    def __init__(
        self,
        obs_dim: int,
        n_agents: int,
        action_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module] = nn.ReLU,
        agent_id: bool = True,
        features_extractor: BaseFeaturesExtractor | None = None,
    ) -> None:
        super().__init__()
        self.n_agents, self.action_dim, self.agent_id = n_agents, action_dim, agent_id
        self.features_extractor = features_extractor
        in_dim = robot_features_dim(obs_dim, features_extractor)
        layers = create_mlp(
            in_dim + n_agents * agent_id, action_dim, net_arch, activation_fn, squash_output=True
        )
        self.mu = nn.Sequential(*layers)
        self.register_buffer("agent_ids", th.eye(n_agents), persistent=False)

    def forward(self, agent_obs: th.Tensor) -> th.Tensor:
        """``mu(o_i)`` for every robot: ``(batch, n_agents, action_dim)``.

        :param agent_obs: the robots' observations, ``(batch, n_agents, ...)``.
        """
        features = robot_features(agent_obs, self.features_extractor)
        return self.mu(with_robot_index(features, self.agent_ids if self.agent_id else None))


class CentralisedCritic(nn.Module):
    """Twin (or ``n_critics``) action-value networks of the copy's joint input (module docs).

    :param obs_dim: size of one robot's (flattened) observation.
    :param n_agents: robots per team.
    :param action_dim: size of one robot's action.
    :param net_arch: hidden layer sizes of each critic.
    :param activation_fn: activation between layers.
    :param n_critics: number of critics (TD3: 2, their minimum is the target).
    :param state_dim: size of the (flattened) global state.
    :param critic_input: what ``x`` holds besides the actions (module docs).
    :param features_extractor: applied to each robot's observation before it enters ``x`` (``None``: none).
    """

    def __init__(
        self,
        obs_dim: int,
        n_agents: int,
        action_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module] = nn.ReLU,
        n_critics: int = 2,
        state_dim: int = 0,
        critic_input: CriticInput = "observations",
        features_extractor: BaseFeaturesExtractor | None = None,
    ) -> None:
        super().__init__()
        self.input_keys = check_critic_input(critic_input)
        self.features_extractor = features_extractor
        sizes = {AGENTS_KEY: n_agents * robot_features_dim(obs_dim, features_extractor), STATE_KEY: state_dim}
        input_dim = sum(sizes[key] for key in self.input_keys) + n_agents * action_dim
        self.q_networks = nn.ModuleList(
            nn.Sequential(*create_mlp(input_dim, 1, net_arch, activation_fn)) for _ in range(n_critics)
        )

    def joint_input(self, obs: PyTorchObs, actions: th.Tensor) -> th.Tensor:
        """``x``: the ``critic_input`` entries of ``obs``, each flattened, then every robot's action,
        ``(batch, input_dim)``.

        :param obs: the joint observation (only the entries the critic reads are needed).
        :param actions: every robot's action, ``(batch, n_agents, action_dim)`` or flattened.
        """
        inputs = []
        for key in self.input_keys:  # each robot's observation through the extractor, if there is one
            entry = robot_features(obs[key], self.features_extractor) if key == AGENTS_KEY else obs[key]
            inputs.append(entry.flatten(start_dim=1).float())
        return th.cat([*inputs, actions.flatten(start_dim=1).float()], dim=1)

    def forward(self, obs: PyTorchObs, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        """Every critic's ``Q_k(x)``, each ``(batch, 1)``.

        :param obs: the joint observation.
        :param actions: every robot's action (scaled to ``[-1, 1]``).
        """
        inputs = self.joint_input(obs, actions)
        return tuple(q_net(inputs) for q_net in self.q_networks)

    def q1_forward(self, obs: PyTorchObs, actions: th.Tensor) -> th.Tensor:
        """The first critic only (the actor's objective), ``(batch, 1)``.

        :param obs: the joint observation.
        :param actions: every robot's action (scaled to ``[-1, 1]``).
        """
        return self.q_networks[0](self.joint_input(obs, actions))


class MATD3Policy(BasePolicy):
    """Shared actor and centralised twin critics, with target copies of both (module docs).

    :param observation_space: ``Dict`` with ``"agents"`` (``Box(n_agents, ...)``) and ``"state"`` (``Box``).
    :param action_space: ``Box(n_agents, action_dim)``, every robot's action.
    :param lr_schedule: learning rate schedule (actor and critics alike).
    :param net_arch: hidden layer sizes, one list for actor and critics or ``{"pi": [...], "qf": [...]}``
        (default ``[400, 300]``, SB3 TD3's).
    :param activation_fn: activation of actor and critics.
    :param agent_id: append each robot's one-hot index to its observation (actor input).
    :param n_critics: number of critics.
    :param optimizer_class: optimizer (default Adam).
    :param optimizer_kwargs: optimizer arguments besides the learning rate.
    :param critic_input: what the critics read besides the actions (module docs); the actor reads the
        robot's own observation whatever it is. :class:`~sb3_ranch.algos.matd3.MATD3` sets it from its own
        ``critic_input``.
    :param features_extractor_class: features extractor applied to each robot's observation, in the actor
        and wherever the critics read the observations (``None``: none; each network has its own copy).
    :param features_extractor_kwargs: its keyword arguments.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        agent_id: bool = True,
        n_critics: int = 2,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        critic_input: CriticInput = "observations",
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=True,
            normalize_images=False,
        )
        check_continuous_joint_spaces(observation_space, action_space)
        if not isinstance(n_critics, int) or n_critics < 1:
            raise ValueError(f"n_critics: must be an integer >= 1, got {n_critics!r}")
        check_critic_input(critic_input)
        self.critic_input = critic_input
        self.features_extractor_class = features_extractor_class
        self.features_extractor_kwargs = dict(features_extractor_kwargs or {})
        self.net_arch = [400, 300] if net_arch is None else net_arch
        self.actor_arch, self.critic_arch = get_actor_critic_arch(self.net_arch)
        self.activation_fn, self.agent_id, self.n_critics = activation_fn, agent_id, n_critics
        agents_space = observation_space[AGENTS_KEY]
        self.n_agents = agents_space.shape[0]
        self.obs_dim = int(np.prod(agents_space.shape[1:]))
        self.state_dim = int(np.prod(observation_space[STATE_KEY].shape))
        self.action_dim = int(np.prod(action_space.shape[1:]))
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        self.actor, self.actor_target = self.make_actor(), self.make_actor()
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic, self.critic_target = self.make_critic(), self.make_critic()
        self.critic_target.load_state_dict(self.critic.state_dict())
        # SB3's TD3 reads each network's optimizer from the network (``actor.optimizer``)
        self.actor.optimizer = self.optimizer_class(
            self.actor.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )
        self.critic.optimizer = self.optimizer_class(
            self.critic.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )
        self.actor_target.train(False)
        self.critic_target.train(False)

    def make_actor(self) -> SharedActor:
        """A fresh shared actor."""
        actor = SharedActor(
            self.obs_dim,
            self.n_agents,
            self.action_dim,
            self.actor_arch,
            self.activation_fn,
            self.agent_id,
            self._robot_extractor(),
        )
        return actor.to(self.device)

    def make_critic(self) -> CentralisedCritic:
        """Fresh centralised critics."""
        critic = CentralisedCritic(
            self.obs_dim,
            self.n_agents,
            self.action_dim,
            self.critic_arch,
            self.activation_fn,
            self.n_critics,
            self.state_dim,
            self.critic_input,
            self._robot_extractor(),
        )
        return critic.to(self.device)

    def _robot_extractor(self) -> BaseFeaturesExtractor | None:
        return robot_extractor(
            self.observation_space, self.features_extractor_class, self.features_extractor_kwargs
        )

    def forward(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        """Every robot's action from its own observation, ``(batch, n_agents, action_dim)`` in ``[-1, 1]``."""
        agent_obs = observation[AGENTS_KEY] if isinstance(observation, dict) else observation
        return self.actor(agent_obs)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Every robot's action from its own observation (decentralised execution), in the action
        space's units.

        :param observation: a joint observation (dict, as the env returns it) or the robots' observations
            alone: ``(n_agents, obs_dim)`` for one team, ``(n_envs, n_agents, obs_dim)`` for several.
        :param state: unused (no recurrent state).
        :param episode_start: unused.
        :param deterministic: unused here: exploration noise is the algorithm's (``action_noise``).
        :return: actions ``(n_agents, action_dim)`` or ``(n_envs, n_agents, action_dim)``, and ``state``.
        """
        batch, single = robot_observation_batch(observation, self.observation_space[AGENTS_KEY])
        self.set_training_mode(False)
        with th.no_grad():
            scaled = self._predict(th.as_tensor(batch, device=self.device)).cpu().numpy()
        actions = self.unscale_action(scaled)
        return (actions[0] if single else actions), state

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            lr_schedule=self._dummy_schedule,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            agent_id=self.agent_id,
            n_critics=self.n_critics,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            critic_input=self.critic_input,
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
        )
        for key in ("normalize_images", "squash_output"):
            data.pop(key, None)
        return data

    def set_training_mode(self, mode: bool) -> None:
        """Training or evaluation mode of the online actor and critics (the targets stay in evaluation).

        :param mode: True for training mode.
        """
        self.actor.train(mode)
        self.critic.train(mode)
        self.training = mode


def check_continuous_joint_spaces(observation_space: spaces.Space, action_space: spaces.Space) -> None:
    """ValueError unless the spaces are a continuous-action joint env's (:mod:`sb3_ranch.envs.joint`).

    :param observation_space: must be ``Dict`` with a ``Box`` ``"agents"`` of shape ``(n_agents, ...)``
        and a ``Box`` ``"state"``.
    :param action_space: must be ``Box(n_agents, action_dim)``.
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
    if not (isinstance(action_space, spaces.Box) and len(action_space.shape) == 2):
        raise ValueError(
            f"action_space: must be Box({n_agents}, action_dim) (one row per robot; the joint env with "
            f"continuous_actions=True), got {action_space}"
        )
    if action_space.shape[0] != n_agents:
        raise ValueError(f"action_space: must have one row per robot ({n_agents}), got {action_space.shape}")


MultiInputPolicy = MATD3Policy
