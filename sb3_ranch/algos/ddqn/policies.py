"""Policies of :class:`~sb3_ranch.algos.ddqn.DDQN`: SB3's DQN Q-networks with a cheaper mode switch.

Double DQN (van Hasselt et al. 2016) changes only how the target is computed (eq. (7) of the paper), not
the network, so the networks are SB3's own. The one change is speed: SB3 calls ``set_training_mode`` before
every ``predict`` and every ``train``, and torch's ``Module.train`` walks the module tree recursively and
sets ``training`` through ``Module.__setattr__``, about a tenth of a small-network DQN step on CartPole
(issue 10, ``docs/benchmarks.md``). Here the Q-network's modules are listed once and their flag is set
directly: the same modules end in the same mode as with SB3 (``q_net`` and the policy; the target network
stays in evaluation mode), and nothing numeric changes. A tree with a module that overrides ``train()``
(or a Q-network that overrides ``set_training_mode``) keeps SB3's own path, so its override still runs.
``device`` is remembered until the policy is moved (SB3 walks the parameters to find it on every
``predict``). The Q-network's forward pass calls each layer's own ``forward`` in turn, without
``nn.Module.__call__`` around each one (:class:`QNetwork`), when no hook could run there: the same functions
on the same tensors, so the same bits, about 15 us less per pass of a 64 x 64 MLP (three passes per
gradient step).

Saved models reference these classes, so loading a DDQN or IDDQN model needs ``sb3_ranch`` (which its
algorithm class needs anyway); models saved with SB3's ``DQNPolicy`` classes load and run unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch as th
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.common.type_aliases import PyTorchObs
from stable_baselines3.dqn import policies as sb3_policies
from torch import nn
from torch.nn.modules import module as torch_module

__all__ = ["CnnPolicy", "DQNPolicy", "MlpPolicy", "MultiInputPolicy", "QNetwork"]


def _plain_modules(q_net: nn.Module) -> tuple[nn.Module, ...]:
    """``q_net`` and its submodules, or () if one overrides torch's ``train`` (or q_net SB3's mode switch)."""
    modules = tuple(q_net.modules())
    plain = all(type(module).train is nn.Module.train for module in modules)
    plain &= getattr(type(q_net), "set_training_mode", None) is BaseModel.set_training_mode
    return modules if plain else ()


def _layer_sequence(features_extractor: nn.Module, q_net: nn.Module) -> tuple[nn.Module, ...]:
    """The modules SB3's ``QNetwork.forward`` runs one after another when its features extractor is SB3's
    ``FlattenExtractor`` and ``q_net`` an ``nn.Sequential``: the flatten layer, then the Sequential's
    children; () for any other network (its own ``__call__`` path is kept)."""
    if type(features_extractor) is not FlattenExtractor or type(q_net) is not nn.Sequential:
        return ()
    return (features_extractor.flatten, *q_net)


def _runs_only_forward(modules: tuple[nn.Module, ...]) -> bool:
    """True if ``module(x)`` would be ``module.forward(x)`` for each of ``modules``: torch's own fast path
    (no module or global hooks), not traced by ``torch.jit`` and not compiled by ``Module.compile``."""
    if (
        torch_module._global_forward_hooks
        or torch_module._global_forward_pre_hooks
        or torch_module._global_backward_hooks
        or torch_module._global_backward_pre_hooks
        or th._C._get_tracing_state()
    ):
        return False
    return not any(
        module._forward_hooks
        or module._forward_pre_hooks
        or module._backward_hooks
        or module._backward_pre_hooks
        or module._compiled_call_impl is not None
        for module in modules
    )


class QNetwork(sb3_policies.QNetwork):
    """SB3's :class:`~stable_baselines3.dqn.policies.QNetwork` whose forward pass calls the layers' own
    ``forward`` one after another (flatten, then each layer of the MLP).

    ``nn.Module.__call__`` costs ~2 us per layer and the gradient step of a 64 x 64 MLP runs seven modules
    three times; calling ``forward`` directly is what ``__call__`` does itself when no hook is registered,
    so the values (and gradients) are the same bits. With a hook anywhere on the path, under ``torch.jit``
    tracing, after ``Module.compile``, or with another features extractor or ``q_net`` than SB3's
    ``FlattenExtractor`` and ``nn.Sequential``, SB3's forward runs unchanged.
    """

    def forward(self, obs: PyTorchObs) -> th.Tensor:
        """The Q-values of ``obs``, shape ``(batch, n_actions)``.

        :param obs: observation batch
        """
        cache = self.__dict__.get("_layers")
        if cache is None or cache[0] is not self.features_extractor or cache[1] is not self.q_net:
            cache = (self.features_extractor, self.q_net)  # rebuilt if a network part was replaced
            cache += (_layer_sequence(*cache),)
            self.__dict__["_layers"] = cache
        layers = cache[2]
        if not layers or not _runs_only_forward((self.features_extractor, self.q_net, *layers)):
            return super().forward(obs)
        features = preprocess_obs(obs, self.observation_space, normalize_images=self.normalize_images)
        for layer in layers:
            features = layer.forward(features)
        return features


class DQNPolicy(sb3_policies.DQNPolicy):
    """SB3's :class:`~stable_baselines3.dqn.policies.DQNPolicy` with the cheaper ``set_training_mode`` and
    a remembered ``device``."""

    @property
    def device(self) -> th.device:
        """The device of the parameters, as SB3's (which walks ``parameters()`` on every ``predict``), kept
        until the module is moved: ``to``, ``cuda``, ``cpu`` and the like all pass through ``_apply``."""
        device = self.__dict__.get("_device")
        if device is None:
            for param in self.parameters():
                device = self.__dict__["_device"] = param.device
                break
            else:
                return super().device  # no parameters yet (during construction): SB3's answer, not kept
        return device

    def _apply(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> DQNPolicy:
        self.__dict__.pop("_device", None)
        return super()._apply(fn, *args, **kwargs)

    def make_q_net(self) -> QNetwork:
        """SB3's ``make_q_net`` (a separate features extractor per network) building :class:`QNetwork`."""
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return QNetwork(**net_args).to(self.device)

    def set_training_mode(self, mode: bool) -> None:
        """Put the Q-network (and the policy) in training or evaluation mode, as SB3 does.

        :param mode: True for training mode, False for evaluation mode
        """
        if not isinstance(mode, bool):
            raise ValueError("training mode is expected to be boolean")  # torch's own message
        cache = self.__dict__.get("_mode_modules")
        if cache is None or cache[0] is not self.q_net:  # built once; rebuilt if q_net was replaced
            cache = (self.q_net, _plain_modules(self.q_net))
            self.__dict__["_mode_modules"] = cache
        if not cache[1]:
            super().set_training_mode(mode)
            return
        for module in cache[1]:
            module.__dict__["training"] = mode  # what Module.__setattr__ does for a plain attribute
        self.training = mode


class MlpPolicy(DQNPolicy):
    """SB3's DQN ``MlpPolicy`` (a flat observation, an MLP Q-network), cheaper mode switch."""


class CnnPolicy(DQNPolicy, sb3_policies.CnnPolicy):
    """SB3's DQN ``CnnPolicy`` (image observations, NatureCNN features), cheaper mode switch."""


class MultiInputPolicy(DQNPolicy, sb3_policies.MultiInputPolicy):
    """SB3's DQN ``MultiInputPolicy`` (dict observations, combined extractor), cheaper mode switch."""
