"""Policies of :class:`~sb3_ranch.algos.qmix.QMIX`: VDN's shared agent network with QMIX's monotonic mixer.

QMIX (Rashid et al. 2018) mixes the robots' chosen Q-values with a two-layer network whose weights are
produced from the global state by hypernetworks. Taking their absolute values makes every weight
non-negative, so ``dQ_tot / dQ_i >= 0`` for every robot: a robot that raises its own ``Q_i`` never lowers
the team's value, and the robots' greedy actions are the joint greedy action (the monotonicity
constraint, eq. (5) of the QMIX paper). The biases come from the state unconstrained; the final bias is a
small state-value network ``V(s)``. Sizes follow PyMARL's defaults (mixing embedding 32, hypernetworks of
one hidden layer of 64 with ReLU, ELU inside the mixer).
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.type_aliases import Schedule
from torch import nn
from torch.nn import functional as F

from sb3_ranch.algos.vdn.policies import JointQPolicy

__all__ = ["MultiInputPolicy", "QMIXPolicy", "QMixer"]


def _hypernetwork(state_dim: int, hidden_dim: int, out_dim: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(state_dim, hidden_dim), nn.ReLU(), nn.Linear(hidden_dim, out_dim))


class QMixer(nn.Module):
    """QMIX's monotonic mixing network, its weights from hypernetworks of the state.

    ``Q_tot = w_2(s) . elu(Q W_1(s) + b_1(s)) + V(s)`` with ``W_1 = |hyper_w_1(s)|`` and
    ``w_2 = |hyper_w_2(s)|`` (non-negative, so ``Q_tot`` is monotonic in every ``Q_i``).

    :param n_agents: robots per team.
    :param state_dim: size of the global state.
    :param embed_dim: width of the mixing layer.
    :param hypernet_dim: hidden width of the weight hypernetworks.
    """

    def __init__(self, n_agents: int, state_dim: int, embed_dim: int = 32, hypernet_dim: int = 64) -> None:
        super().__init__()
        self.n_agents, self.embed_dim = n_agents, embed_dim
        self.hyper_w_1 = _hypernetwork(state_dim, hypernet_dim, n_agents * embed_dim)
        self.hyper_b_1 = nn.Linear(state_dim, embed_dim)
        self.hyper_w_2 = _hypernetwork(state_dim, hypernet_dim, embed_dim)
        self.state_value = _hypernetwork(state_dim, embed_dim, 1)

    def weights(self, state: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor]:
        """The mixer's parameters for each state: ``W_1 (batch, n_agents, embed)`` and
        ``w_2 (batch, embed, 1)``, both ``>= 0``; ``b_1 (batch, 1, embed)``, ``V (batch, 1, 1)``.

        :param state: the global state, ``(batch, state_dim)``.
        """
        w_1 = th.abs(self.hyper_w_1(state)).view(-1, self.n_agents, self.embed_dim)
        b_1 = self.hyper_b_1(state).view(-1, 1, self.embed_dim)
        w_2 = th.abs(self.hyper_w_2(state)).view(-1, self.embed_dim, 1)
        return w_1, b_1, w_2, self.state_value(state).view(-1, 1, 1)

    def forward(self, agent_qs: th.Tensor, state: th.Tensor) -> th.Tensor:
        """``Q_tot``, ``(batch, 1)``.

        :param agent_qs: the robots' chosen Q-values, ``(batch, n_agents)``.
        :param state: the global state, ``(batch, state_dim)``.
        """
        w_1, b_1, w_2, value = self.weights(state.flatten(start_dim=1))
        hidden = F.elu(th.bmm(agent_qs.unsqueeze(1), w_1) + b_1)
        return (th.bmm(hidden, w_2) + value).view(-1, 1)


class QMIXPolicy(JointQPolicy):
    """:class:`~sb3_ranch.algos.vdn.policies.JointQPolicy` whose mixer is :class:`QMixer`.

    :param observation_space: ``Dict`` with ``"agents"`` and ``"state"`` (the joint env's).
    :param action_space: ``MultiDiscrete([n_actions] * n_agents)``.
    :param lr_schedule: learning rate schedule.
    :param net_arch: hidden layer sizes of the agent network (default ``[64, 64]``).
    :param activation_fn: activation of the agent network.
    :param agent_id: append each robot's one-hot index to its observation.
    :param mixing_embed_dim: width of the mixing layer.
    :param hypernet_embed_dim: hidden width of the weight hypernetworks.
    :param optimizer_class: optimizer (default Adam).
    :param optimizer_kwargs: optimizer arguments besides the learning rate.
    :param features_extractor_class: features extractor of the agent network (one robot's observation).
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
        mixing_embed_dim: int = 32,
        hypernet_embed_dim: int = 64,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
    ) -> None:
        for name, value in (
            ("mixing_embed_dim", mixing_embed_dim),
            ("hypernet_embed_dim", hypernet_embed_dim),
        ):
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}: must be an integer >= 1, got {value!r}")
        # read by make_mixer, which the parent's constructor calls
        self.mixing_embed_dim, self.hypernet_embed_dim = mixing_embed_dim, hypernet_embed_dim
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch=net_arch,
            activation_fn=activation_fn,
            agent_id=agent_id,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            features_extractor_class=features_extractor_class,
            features_extractor_kwargs=features_extractor_kwargs,
        )

    def make_mixer(self) -> QMixer:
        """QMIX's monotonic mixer over this team's robots and state."""
        return QMixer(self.n_agents, self.state_dim, self.mixing_embed_dim, self.hypernet_embed_dim)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(mixing_embed_dim=self.mixing_embed_dim, hypernet_embed_dim=self.hypernet_embed_dim)
        return data


MultiInputPolicy = QMIXPolicy
