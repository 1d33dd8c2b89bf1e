"""DDQN's / IDDQN's policies: SB3's DQN networks; their mode switch leaves every module as SB3's does."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.dqn import policies as sb3_policies

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.algos.ddqn import policies


def _flags(policy) -> list[tuple[str, bool]]:
    return [(name, module.training) for name, module in policy.named_modules()]


BOX = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
IMAGE = gym.spaces.Box(0, 255, (1, 40, 40), np.uint8)  # channel-first, as SB3 hands it over


def _pair(ours, theirs, space=BOX, **kwargs):
    args = (space, gym.spaces.Discrete(3), lambda _: 1e-3)
    return ours(*args, **kwargs), theirs(*args, **kwargs)


@pytest.mark.parametrize(
    "ours, theirs, space",
    [
        (policies.MlpPolicy, sb3_policies.MlpPolicy, BOX),
        (policies.CnnPolicy, sb3_policies.CnnPolicy, IMAGE),
        (policies.MultiInputPolicy, sb3_policies.MultiInputPolicy, gym.spaces.Dict({"a": BOX, "b": BOX})),
    ],
)
def test_mode_switch_leaves_every_module_as_sb3_does(ours, theirs, space):
    mine, reference = _pair(ours, theirs, space, net_arch=[8, 8])
    assert _flags(mine) == _flags(reference)
    for mode in (True, True, False, False, True, False):  # repeated and alternating switches
        mine.set_training_mode(mode)
        reference.set_training_mode(mode)
        assert _flags(mine) == _flags(reference)
    assert not mine.q_net_target.training  # the target network stays in evaluation mode
    assert isinstance(mine, theirs) and type(mine.features_extractor) is type(reference.features_extractor)
    with pytest.raises(ValueError, match="boolean"):
        mine.set_training_mode(1)


class CountingExtractor(FlattenExtractor):
    calls: list[bool] = []

    def train(self, mode: bool = True):
        CountingExtractor.calls.append(mode)
        return super().train(mode)


def test_a_module_that_overrides_train_keeps_sb3s_path_and_its_override_runs():
    CountingExtractor.calls.clear()
    mine, reference = _pair(
        policies.MlpPolicy, sb3_policies.MlpPolicy, features_extractor_class=CountingExtractor
    )
    mine.set_training_mode(True)
    reference.set_training_mode(True)
    assert CountingExtractor.calls[-2:] == [True, True]  # ours called the override like SB3's did
    assert _flags(mine) == _flags(reference)


def test_a_replaced_q_network_is_switched_too():
    mine, _ = _pair(policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[8])
    mine.set_training_mode(True)
    mine.q_net = mine.make_q_net()
    mine.q_net.train(False)
    mine.set_training_mode(True)
    assert all(module.training for module in mine.q_net.modules())


@pytest.mark.parametrize("algo", [DDQN, IDDQN])
def test_algorithms_use_the_policies_and_models_reload(algo, tmp_path):
    th.manual_seed(0)
    model = algo("MlpPolicy", "CartPole-v1", learning_starts=50, buffer_size=500, seed=0)
    assert type(model.policy) is policies.MlpPolicy
    model.learn(120)
    model.save(tmp_path / "m.zip")
    loaded = algo.load(tmp_path / "m.zip")
    obs = np.zeros((1, 4), np.float32)
    assert type(loaded.policy) is policies.MlpPolicy
    assert np.array_equal(
        model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0]
    )
    assert not loaded.policy.training and not loaded.policy.q_net.training


def test_the_remembered_device_follows_a_move():
    mine, reference = _pair(policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[8, 8])
    assert mine.device == reference.device == th.device("cpu")
    assert mine.__dict__["_device"] == th.device("cpu")  # remembered
    moved = mine.to(th.device("meta"))  # a device every torch build has, without storage
    assert moved is mine and mine.device == th.device("meta") == next(mine.parameters()).device
    mine.to_empty(device="cpu")  # to_empty passes through _apply too
    assert mine.device == th.device("cpu") == next(mine.parameters()).device


def _forward_and_grads(policy, obs: th.Tensor) -> tuple[th.Tensor, list[th.Tensor]]:
    policy.q_net.zero_grad(set_to_none=True)
    q_values = policy.q_net(obs)
    (q_values**2).sum().backward()
    return q_values.detach(), [p.grad.clone() for p in policy.q_net.parameters()]


@pytest.mark.parametrize("activation", [th.nn.ReLU, th.nn.Tanh])
def test_the_direct_forward_gives_sb3s_values_and_gradients_bit_for_bit(activation):
    th.manual_seed(0)
    mine, reference = _pair(
        policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[64, 64], activation_fn=activation
    )
    reference.load_state_dict(mine.state_dict())
    assert type(mine.q_net) is policies.QNetwork and type(mine.q_net_target) is policies.QNetwork
    obs = th.randn(128, 4) * 3
    values, grads = _forward_and_grads(mine, obs)
    expected_values, expected_grads = _forward_and_grads(reference, obs)
    assert th.equal(values, expected_values)
    assert all(th.equal(a, b) for a, b in zip(grads, expected_grads, strict=True))
    assert len(mine.q_net.__dict__["_layers"][2]) == 6  # flatten + 3 Linear + 2 activations: the direct path


def test_a_hook_on_any_layer_or_a_global_hook_is_called():
    mine, _ = _pair(policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[8, 8])
    obs = th.randn(5, 4)
    seen: list[tuple[int, ...]] = []
    handle = mine.q_net.q_net[1].register_forward_hook(lambda module, inp, out: seen.append(tuple(out.shape)))
    with th.no_grad():
        mine.q_net(obs)
    handle.remove()
    assert seen == [(5, 8)]
    handle = th.nn.modules.module.register_module_forward_pre_hook(lambda module, inp: seen.append((0,)))
    try:
        with th.no_grad():
            mine.q_net(obs)
    finally:
        handle.remove()
    assert seen.count((0,)) == 9  # QNetwork, extractor, flatten, Sequential and its 5 layers: __call__ ran
    with th.no_grad():
        mine.q_net(obs)
    assert len(seen) == 10  # both hooks removed: nothing called any more


class DoublingExtractor(FlattenExtractor):
    def forward(self, observations: th.Tensor) -> th.Tensor:
        return 2 * super().forward(observations)


def test_other_extractors_and_a_replaced_q_net_keep_sb3s_forward():
    mine, reference = _pair(
        policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[8], features_extractor_class=DoublingExtractor
    )
    reference.load_state_dict(mine.state_dict())
    obs = th.randn(3, 4)
    with th.no_grad():
        assert th.equal(mine.q_net(obs), reference.q_net(obs))  # the extractor's own forward ran
        assert mine.q_net.__dict__["_layers"][2] == ()
        mine, _ = _pair(policies.MlpPolicy, sb3_policies.MlpPolicy, net_arch=[8])
        mine.q_net(obs)
        mine.q_net.q_net = th.nn.Sequential(th.nn.Linear(4, 3))  # replaced: the cache follows
        assert th.equal(mine.q_net(obs), mine.q_net.q_net(obs))
