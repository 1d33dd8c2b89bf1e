"""Policies of :class:`~sb3_ranch.algos.mappo.MAPPO`: a decentralised actor and a centralised value function.

Observations are ``{"obs": o_i, "state": s}`` (:mod:`sb3_ranch.algos.mappo.state_vec_env`). The actor
(policy network) reads the robot's own observation ``o_i`` only; the value function reads ``(o_i, s)``, the
"agent-specific global state" of the MAPPO paper (the robot's observation, which holds its one-hot index
under ``obs_agent_id``, beside the copy's state). Two :class:`KeysExtractor` pick those keys, and
:class:`SplitMlpExtractor` builds SB3's policy and value MLPs on their different input sizes; every other
part (action distribution, value head, orthogonal initialisation, optimizer) is SB3's
``ActorCriticPolicy``. At execution the robots' observations alone suffice: :meth:`MAPPOPolicy.predict`
accepts an ``(n_agents, obs_dim)`` array as the evaluation loop passes it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_ranch.algos.mappo.state_vec_env import OBS_KEY
from sb3_ranch.envs.joint import STATE_KEY

__all__ = ["KeysExtractor", "MAPPOPolicy", "MultiInputPolicy", "SplitMlpExtractor"]

#: what each network reads
ACTOR_KEYS, CRITIC_KEYS = (OBS_KEY,), (OBS_KEY, STATE_KEY)


class KeysExtractor(BaseFeaturesExtractor):
    """The flattened entries ``keys`` of a ``Dict`` observation, concatenated; other entries are never read.

    :param observation_space: the ``Dict`` observation space.
    :param keys: the entries to read, in this order.
    :param obs_extractor_class: a features extractor for the robot's own observation (the ``"obs"`` entry),
        applied before it is concatenated (``None``: the entry itself).
    :param obs_extractor_kwargs: its keyword arguments.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        keys: Sequence[str] = ACTOR_KEYS,
        obs_extractor_class: type[BaseFeaturesExtractor] | None = None,
        obs_extractor_kwargs: dict[str, Any] | None = None,
    ) -> None:
        missing = [key for key in keys if key not in observation_space.spaces]
        if missing:
            raise ValueError(f"keys: {missing} not in the observation space {list(observation_space.spaces)}")
        obs_extractor = None
        if obs_extractor_class is not None:
            obs_extractor = obs_extractor_class(observation_space[OBS_KEY], **(obs_extractor_kwargs or {}))
        sizes = {key: get_flattened_obs_dim(observation_space[key]) for key in keys}
        if obs_extractor is not None and OBS_KEY in sizes:
            sizes[OBS_KEY] = obs_extractor.features_dim
        super().__init__(observation_space, sum(sizes.values()))
        self.keys, self.obs_extractor = tuple(keys), obs_extractor

    def forward(self, observations: PyTorchObs) -> th.Tensor:
        entries = []
        for key in self.keys:
            entry = observations[key].flatten(start_dim=1).float()
            entries.append(self.obs_extractor(entry) if key == OBS_KEY and self.obs_extractor else entry)
        return th.cat(entries, dim=1)


class SplitMlpExtractor(nn.Module):
    """SB3's ``MlpExtractor`` for inputs of different sizes: the policy MLP on the actor's features, the
    value MLP on the critic's.

    :param pi_dim: size of the actor's features.
    :param vf_dim: size of the critic's features.
    :param net_arch: hidden sizes, one list for both or ``{"pi": [...], "vf": [...]}``.
    :param activation_fn: activation after every hidden layer.
    """

    def __init__(
        self,
        pi_dim: int,
        vf_dim: int,
        net_arch: list[int] | dict[str, list[int]],
        activation_fn: type[nn.Module],
    ) -> None:
        super().__init__()
        pi_arch = net_arch.get("pi", []) if isinstance(net_arch, dict) else net_arch
        vf_arch = net_arch.get("vf", []) if isinstance(net_arch, dict) else net_arch
        self.policy_net = nn.Sequential(*create_mlp(pi_dim, 0, list(pi_arch), activation_fn))
        self.value_net = nn.Sequential(*create_mlp(vf_dim, 0, list(vf_arch), activation_fn))
        self.latent_dim_pi = pi_arch[-1] if pi_arch else pi_dim
        self.latent_dim_vf = vf_arch[-1] if vf_arch else vf_dim

    def forward(self, features: tuple[th.Tensor, th.Tensor]) -> tuple[th.Tensor, th.Tensor]:
        """``(latent_pi, latent_vf)`` of the actor's and the critic's features."""
        pi_features, vf_features = features
        return self.forward_actor(pi_features), self.forward_critic(vf_features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value_net(features)


class MAPPOPolicy(ActorCriticPolicy):
    """SB3's ``ActorCriticPolicy`` whose actor reads ``"obs"`` and whose value function reads ``"obs"``
    and ``"state"`` (module docs).

    :param observation_space: ``Dict({"obs": Box, "state": Box})``.
    :param action_space: one robot's action space.
    :param lr_schedule: learning rate schedule.
    :param net_arch: hidden sizes of the policy and value MLPs (default ``[64, 64]``, SB3 PPO's), or
        ``{"pi": [...], "vf": [...]}``.
    :param activation_fn: activation of both MLPs.
    :param ortho_init: SB3's orthogonal initialisation.
    :param use_sde: generalised state-dependent exploration (``Box`` actions only).
    :param log_std_init: initial log standard deviation (``Box`` actions).
    :param optimizer_class: optimizer (default Adam).
    :param optimizer_kwargs: optimizer arguments besides the learning rate.
    :param features_extractor_class: a features extractor for the robot's own observation (the ``"obs"``
        entry), in the actor and the value function alike (``None``: none); the keys are always picked by
        :class:`KeysExtractor`.
    :param features_extractor_kwargs: its keyword arguments.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.Tanh,
        ortho_init: bool = True,
        use_sde: bool = False,
        log_std_init: float = 0.0,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
    ) -> None:
        if not (
            isinstance(observation_space, spaces.Dict) and set(CRITIC_KEYS) <= set(observation_space.spaces)
        ):
            raise ValueError(
                "observation_space: must be Dict({'obs': Box, 'state': Box}), the env of "
                f"sb3_ranch.algos.mappo.make_robot_state_vec_env; got {observation_space}"
            )
        # read by _build_mlp_extractor, which the parent's constructor calls
        self.obs_extractor = {
            "obs_extractor_class": features_extractor_class,
            "obs_extractor_kwargs": dict(features_extractor_kwargs or {}),
        }
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch=net_arch,
            activation_fn=activation_fn,
            ortho_init=ortho_init,
            use_sde=use_sde,
            log_std_init=log_std_init,
            features_extractor_class=KeysExtractor,
            features_extractor_kwargs={"keys": ACTOR_KEYS, **self.obs_extractor},
            share_features_extractor=False,
            normalize_images=False,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
        )

    def _build_mlp_extractor(self) -> None:
        # the parent made both extractors from features_extractor_kwargs (the actor's keys): the critic's
        # reads the state too; _build creates the value head and the optimizer after this
        self.vf_features_extractor = KeysExtractor(self.observation_space, CRITIC_KEYS, **self.obs_extractor)
        self.mlp_extractor = SplitMlpExtractor(
            self.pi_features_extractor.features_dim,
            self.vf_features_extractor.features_dim,
            self.net_arch,
            self.activation_fn,
        ).to(self.device)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions from the robots' own observations (the state is never read: decentralised execution).

        :param observation: ``{"obs": ..., "state": ...}`` as the env returns it, or the robots'
            observations alone (``(obs_dim,)`` for one robot, ``(n, obs_dim)`` for several).
        :param state: unused (no recurrent state).
        :param episode_start: unused.
        :param deterministic: the most likely action instead of a sample.
        """
        if isinstance(observation, dict):
            observation = {key: value for key, value in observation.items() if key in ACTOR_KEYS}
        else:
            observation = {OBS_KEY: observation}
        return super().predict(observation, state, episode_start, deterministic)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            features_extractor_class=self.obs_extractor["obs_extractor_class"],
            features_extractor_kwargs=self.obs_extractor["obs_extractor_kwargs"],
        )
        for key in (
            "normalize_images",
            "squash_output",
            "full_std",
            "use_expln",
        ):
            data.pop(key, None)
        return data


MultiInputPolicy = MAPPOPolicy
