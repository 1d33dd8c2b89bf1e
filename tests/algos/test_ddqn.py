"""DDQN: the double-DQN target (eq. 7) and loss against hand-computed values, priority feedback, importance
weights, and the SB3 contract shared with IDDQN (save/load, seeding, several envs)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.buffers import (
    BufferStatistics,
    PrioritizedReplayBuffer,
    PriorityFeedback,
    TDErrorConsumer,
    TSValueReplayBuffer,
)

GAMMA = 0.9
# Two hand-made CartPole transitions; with the linear Q-nets of ``linear_model`` (Q(s) = W s):
#   1) s=(0.5,-1,0,0), a=0, r=0.5, s'=(1,2,0,0), not done: online Q(s') = (1, 2) -> a* = 1;
#      target Q(s') = (3, 1) -> y = 0.5 + 0.9 * 1 = 1.4 (DQN's max target would be 0.5 + 0.9 * 3 = 3.2);
#      Q(s, a) = 0.5 -> sigma = 0.9, Huber 0.5 * 0.9^2 = 0.405
#   2) s=(2,0,0,0), a=1, r=-1, done -> y = -1; Q(s, a) = 0 -> sigma = -1, Huber 1 - 0.5 = 0.5
OBS = np.array([[0.5, -1, 0, 0], [2, 0, 0, 0]], dtype=np.float32)
NEXT_OBS = np.array([[1, 2, 0, 0], [1, 2, 0, 0]], dtype=np.float32)
ACTIONS = np.array([0, 1])
REWARDS = np.array([0.5, -1.0], dtype=np.float32)
DONES = np.array([0.0, 1.0], dtype=np.float32)
SIGMA = np.array([0.9, -1.0])
HUBER = np.array([0.405, 0.5])


def linear_model(model_class: type[DQN] = DDQN, **kwargs) -> DQN:
    """A model on CartPole whose Q-nets are linear maps set by hand (no hidden layer, zero bias)."""
    model = model_class(
        "MlpPolicy",
        "CartPole-v1",
        gamma=GAMMA,
        learning_rate=0.0,
        learning_starts=0,
        buffer_size=64,
        policy_kwargs={"net_arch": []},
        **kwargs,
    )
    online = th.zeros(2, 4)
    online[0, 0] = online[1, 1] = 1.0
    target = th.zeros(2, 4)
    target[0, 0], target[1, 1] = 3.0, 0.5
    with th.no_grad():
        for net, weight in ((model.q_net, online), (model.q_net_target, target)):
            (linear,) = [m for m in net.modules() if isinstance(m, th.nn.Linear)]
            linear.weight.copy_(weight)
            linear.bias.zero_()
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def hand_samples(discounts: th.Tensor | None = None) -> ReplayBufferSamples:
    return ReplayBufferSamples(
        th.tensor(OBS),
        th.tensor(ACTIONS).reshape(-1, 1),
        th.tensor(NEXT_OBS),
        th.tensor(DONES).reshape(-1, 1),
        th.tensor(REWARDS).reshape(-1, 1),
        discounts,
    )


def fill_with_hand_transitions(model: DQN) -> None:
    for i in range(2):
        model.replay_buffer.add(
            OBS[i : i + 1],
            NEXT_OBS[i : i + 1],
            ACTIONS[i : i + 1],
            REWARDS[i : i + 1],
            DONES[i : i + 1],
            [{}],
        )


class SampleSpy:
    """Wraps a real buffer's ``sample`` / ``update_priorities`` and records what passed through."""

    def __init__(self, buffer: ReplayBuffer) -> None:
        self.samples, self.updates = [], []
        self._sample, self._update = buffer.sample, getattr(buffer, "update_priorities", None)
        buffer.sample = self.sample
        if self._update is not None:
            buffer.update_priorities = self.update_priorities

    def sample(self, *args, **kwargs):
        self.samples.append(self._sample(*args, **kwargs))
        return self.samples[-1]

    def update_priorities(self, indices, td_errors) -> None:
        self.updates.append((np.array(indices), np.array(td_errors)))
        self._update(indices, td_errors)


def which_transition(samples) -> np.ndarray:
    """Index (0 or 1) of the hand transition behind each sampled row."""
    return np.argmin(np.abs(samples.observations.numpy()[:, None, :] - OBS[None]).sum(-1), axis=1)


def test_double_q_target_matches_eq_7_by_hand() -> None:
    model = linear_model()
    with th.no_grad():
        target = model._double_q_target(hand_samples())
    assert target.numpy().ravel() == pytest.approx([1.4, -1.0])
    # SB3's n-step discounts replace gamma when the buffer gives them
    with th.no_grad():
        target = model._double_q_target(hand_samples(discounts=th.tensor([[0.81], [0.81]])))
    assert target.numpy().ravel() == pytest.approx([0.5 + 0.81, -1.0])


def test_td_errors_hook_is_eq_3_with_the_double_target() -> None:
    model = linear_model()
    model.policy.set_training_mode(True)
    modes = []
    model.q_net.register_forward_hook(lambda module, args, out: modes.append(module.training))
    assert model._td_errors(hand_samples()) == pytest.approx(SIGMA)
    assert modes and not any(modes)  # evaluated in eval mode (no dropout, batch-norm stats untouched)
    assert model.policy.training  # ... and the previous mode is restored


def test_train_minimises_the_huber_loss_of_the_double_target() -> None:
    model = linear_model()
    fill_with_hand_transitions(model)
    spy = SampleSpy(model.replay_buffer)
    model.train(gradient_steps=3, batch_size=8)
    rows = [which_transition(s) for s in spy.samples]
    assert model.logger.name_to_value["train/loss"] == pytest.approx(np.mean([HUBER[r].mean() for r in rows]))
    expected_td = np.mean([np.abs(SIGMA[r]).mean() for r in rows])
    assert model.logger.name_to_value["train/td_error_abs_mean"] == pytest.approx(expected_td, rel=1e-5)
    assert model.logger.name_to_value["train/target_tau"] == model.tau


def test_prioritized_buffer_gets_abs_td_errors_and_weights_the_loss() -> None:
    model = linear_model(
        replay_buffer_class=PrioritizedReplayBuffer,
        replay_buffer_kwargs={"importance_sampling": True, "alpha": 1.0},
        seed=0,
    )
    fill_with_hand_transitions(model)
    model.replay_buffer.sample(1)  # new slots enter the sum tree at the first sample
    # Unequal IS weights, but not so skewed that a batch of 16 could miss one of the two transitions
    # (priorities 1 : 2 -> both drawn with probability 1 - (1/3)^16 - (2/3)^16 > 0.998; the seed fixes it).
    model.replay_buffer.update_priorities(np.array([0, 1]), np.array([1.0, 2.0]))
    spy = SampleSpy(model.replay_buffer)
    model.train(gradient_steps=1, batch_size=16)
    (samples,), ((indices, td_abs),) = spy.samples, spy.updates
    rows = which_transition(samples)
    weights = samples.weights.numpy().ravel()
    assert len(set(weights.round(6))) > 1  # the check below is not the unweighted mean
    assert model.logger.name_to_value["train/loss"] == pytest.approx(np.mean(weights * HUBER[rows]), rel=1e-5)
    np.testing.assert_array_equal(indices, samples.indices)
    np.testing.assert_allclose(td_abs, np.abs(SIGMA[rows]), rtol=1e-5)


def test_thinning_weights_of_the_ts_buffer_reach_the_loss() -> None:
    """The TS buffer's thinning variant stores ``1 / pi`` per transition; DDQN's loss is weighted by it."""
    model = linear_model(
        replay_buffer_class=TSValueReplayBuffer,
        # chi = 4 spreads the two transitions' priorities: pi = 0.56 and 0.84 (sum 0.7 K over K = 16)
        replay_buffer_kwargs={"admission_mode": "thinning", "admission_exponent": 4.0, "use_refresh": False},
        seed=0,
    )
    for _ in range(8):  # 16 staged transitions: one full TS flush
        fill_with_hand_transitions(model)
    buffer = model.replay_buffer
    assert buffer.n_flushes == 1 and 0 < buffer.n_admitted < 16
    spy = SampleSpy(buffer)
    model.train(gradient_steps=1, batch_size=32)
    (samples,) = spy.samples
    rows = which_transition(samples)
    weights = samples.weights.numpy().ravel()
    assert len(set(weights.round(6))) == 2  # one weight per hand transition, unequal
    np.testing.assert_allclose(
        weights,
        buffer._inverse_admission[samples.indices] / buffer._inverse_admission[: buffer._count].mean(),
    )
    assert model.logger.name_to_value["train/loss"] == pytest.approx(np.mean(weights * HUBER[rows]), rel=1e-5)


@pytest.mark.parametrize(
    ("buffer_class", "implements"),
    [(ReplayBuffer, False), (PrioritizedReplayBuffer, True), (TSValueReplayBuffer, True)],
)
def test_buffer_contract(buffer_class: type, implements: bool) -> None:
    """Our buffers implement the three protocols DDQN checks; SB3's own buffer none (plain replay)."""
    env = gym.make("CartPole-v1")
    buffer = buffer_class(64, env.observation_space, env.action_space, device="cpu")
    for protocol in (PriorityFeedback, TDErrorConsumer, BufferStatistics):
        assert isinstance(buffer, protocol) is implements


def test_buffer_accepting_a_seed_gets_the_algorithm_seed() -> None:
    user_kwargs = {"alpha": 0.6}
    model = DDQN(
        "MlpPolicy",
        "CartPole-v1",
        buffer_size=100,
        seed=123,
        replay_buffer_class=PrioritizedReplayBuffer,
        replay_buffer_kwargs=user_kwargs,
    )
    assert model.replay_buffer.seed == 123
    assert user_kwargs == {"alpha": 0.6}  # the caller's mapping is not written into
    assert DDQN("MlpPolicy", "CartPole-v1", buffer_size=100, seed=5).replay_buffer_kwargs == {}


def test_ddqn_keeps_sb3_dqn_defaults() -> None:
    ddqn, dqn = DDQN("MlpPolicy", "CartPole-v1"), DQN("MlpPolicy", "CartPole-v1")
    for name in ("learning_rate", "buffer_size", "batch_size", "tau", "gamma", "target_update_interval"):
        assert getattr(ddqn, name) == getattr(dqn, name)
    assert type(ddqn.replay_buffer) is ReplayBuffer


# ---------------------------------------------------------------- shared SB3 contract, both classes

QUICK = {"learning_starts": 100, "buffer_size": 2000, "train_freq": 4, "batch_size": 32}


@pytest.mark.parametrize("model_class", [DDQN, IDDQN])
def test_save_load_gives_identical_predictions(model_class: type[DQN], tmp_path) -> None:
    model = model_class("MlpPolicy", "CartPole-v1", seed=0, **QUICK).learn(600)
    model.save(tmp_path / "model")
    loaded = model_class.load(tmp_path / "model", device="cpu")
    observations = np.random.default_rng(0).normal(size=(64, 4)).astype(np.float32)
    np.testing.assert_array_equal(
        model.predict(observations, deterministic=True)[0],
        loaded.predict(observations, deterministic=True)[0],
    )
    with th.no_grad():
        obs = th.tensor(observations)
        assert th.equal(model.q_net(obs), loaded.q_net(obs))
        assert th.equal(model.q_net_target(obs), loaded.q_net_target(obs))
    assert loaded.tau == model.tau


@pytest.mark.parametrize("model_class", [DDQN, IDDQN])
def test_same_seed_gives_identical_runs(model_class: type[DQN]) -> None:
    def run(seed: int) -> DQN:
        return model_class("MlpPolicy", "CartPole-v1", seed=seed, **QUICK).learn(800)

    first, second, other = run(7), run(7), run(8)
    for a, b in zip(first.policy.parameters(), second.policy.parameters(), strict=True):
        assert th.equal(a, b)
    np.testing.assert_array_equal(first.replay_buffer.observations, second.replay_buffer.observations)
    np.testing.assert_array_equal(first.replay_buffer.actions, second.replay_buffer.actions)
    assert any(
        not th.equal(a, b) for a, b in zip(first.policy.parameters(), other.policy.parameters(), strict=True)
    )


@pytest.mark.parametrize("model_class", [DDQN, IDDQN])
def test_four_envs(model_class: type[DQN]) -> None:
    env = make_vec_env("CartPole-v1", n_envs=4, seed=0)
    model = model_class("MlpPolicy", env, seed=0, target_update_interval=8, **QUICK).learn(2000)
    assert model.replay_buffer.n_envs == 4
    assert model.num_timesteps >= 2000 and model._n_updates > 0
    assert np.isfinite(model.logger.name_to_value["train/loss"])
    if model_class is IDDQN:
        stats = model.replay_buffer.stats()
        assert stats["buffer/size"] > 0 and stats["buffer/ts_flushes"] > 0
