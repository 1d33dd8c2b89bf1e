"""PrioritizedReplayBuffer: proportional PER (Schaul et al. 2016) on the sum tree."""

import pickle

import numpy as np
import pytest
from buffer_helpers import ACTION_SPACE, OBS_SPACE
from scipy.stats import chisquare
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_ranch.buffers import PrioritizedReplayBuffer


def make(feeder, buffer_size=16, **kwargs):
    kwargs.setdefault("seed", 0)
    return PrioritizedReplayBuffer(
        buffer_size, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=feeder.n_envs, **kwargs
    )


def test_storage_is_sb3s(feeder):
    ours, sb3 = make(feeder, 12), ReplayBuffer(12, OBS_SPACE, ACTION_SPACE, device="cpu")
    twin = type(feeder)()
    for step in range(29):
        feeder.add(ours, 0.0, done=step % 5 == 0, truncated=step % 10 == 0)
        twin.add(sb3, 0.0, done=step % 5 == 0, truncated=step % 10 == 0)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(ours, name), getattr(sb3, name))
    assert (ours.pos, ours.full, ours.size()) == (sb3.pos, sb3.full, sb3.size())


def test_new_transitions_enter_at_max_priority(feeder):
    buffer = make(feeder, alpha=1.0, epsilon=0.5)
    feeder.add_many(buffer, np.zeros(4))
    np.testing.assert_array_equal(buffer.sample(8).weights.numpy(), 1.0)  # all at priority 1
    buffer.update_priorities(np.array([0, 1]), np.array([2.5, -0.5]))  # (|d| + 0.5) ** 1 = 3, 1
    feeder.add(buffer)
    buffer.sample(1)  # applies the pending slot
    np.testing.assert_allclose(buffer._sample_tree.leaves[:5], [3.0, 1.0, 1.0, 1.0, 3.0])
    assert buffer.stats()["buffer/priority_max"] == 3.0


def test_sampling_is_proportional_to_priority_power_alpha(feeder):
    buffer = make(feeder, 8, alpha=0.6, epsilon=1e-6)
    feeder.add_many(buffer, np.zeros(8))
    td = np.array([0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
    buffer.update_priorities(np.arange(8), td)
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(50)])
    p = (np.abs(td) + 1e-6) ** 0.6
    assert chisquare(np.bincount(draws, minlength=8), p / p.sum() * draws.size).pvalue > 1e-4


def test_importance_weights_and_beta_annealing(feeder):
    buffer = make(feeder, 8, alpha=0.6, beta0=0.4)
    feeder.add_many(buffer, np.zeros(8))
    td = np.arange(8.0)
    buffer.update_priorities(np.arange(8), td)
    p = (td + 1e-6) ** 0.6
    prob = p / p.sum()
    for progress, beta in [(0.0, 0.4), (0.5, 0.7), (1.0, 1.0)]:
        buffer.set_training_progress(progress)
        assert buffer.beta == pytest.approx(beta)
        samples = buffer.sample(32)
        w = (8 * prob[samples.indices]) ** -beta
        np.testing.assert_allclose(samples.weights[:, 0].numpy(), w / w.max(), rtol=1e-5)
    off = make(type(feeder)(), 8, importance_sampling=False)
    feeder.add_many(off, np.zeros(8))
    off.update_priorities(np.arange(8), td)
    assert (off.sample(16).weights == 1).all()


def test_alpha_zero_is_uniform(feeder):
    buffer = make(feeder, 10, alpha=0.0)
    feeder.add_many(buffer, np.zeros(10))
    buffer.update_priorities(np.arange(10), np.arange(10.0) ** 3)
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(20)])
    assert chisquare(np.bincount(draws, minlength=10)).pvalue > 1e-4


def test_fifo_overwrite_resets_to_max_priority(feeder):
    buffer = make(feeder, 4, alpha=1.0, epsilon=1e-6)
    feeder.add_many(buffer, np.zeros(4))
    buffer.update_priorities(np.arange(4), np.array([0.0, 0.0, 0.0, 9.0]))
    feeder.add_many(buffer, np.zeros(2))  # overwrites slots 0, 1
    stats = buffer.stats()
    assert stats["buffer/evicted"] == 2 and stats["buffer/admitted"] == 6
    assert stats["buffer/priority_mean"] == pytest.approx((9.0 * 3 + 1e-6) / 4)
    buffer.sample(1)  # the overwritten slots' tree update is batched until the next sample
    np.testing.assert_allclose(buffer._sample_tree.leaves, [9.0, 9.0, 1e-6, 9.0], rtol=1e-6)


def test_n_envs_3_and_consistency(feeder3):
    buffer = make(feeder3, 30)
    for _ in range(14):
        feeder3.add(buffer)
    samples = buffer.sample(64)
    feeder3.check_samples(buffer, samples)
    buffer.update_priorities(samples.indices, np.ones(64))
    assert buffer.stats()["buffer/size"] == 30


def test_pickle_round_trip(feeder):
    buffer = make(feeder, 16)
    feeder.add_many(buffer, np.zeros(20))
    buffer.update_priorities(buffer.sample(8).indices, np.arange(8.0))
    feeder.add(buffer)  # one pending slot, applied after loading
    clone = pickle.loads(pickle.dumps(buffer))
    np.testing.assert_array_equal(clone.sample(16).indices, buffer.sample(16).indices)
    np.testing.assert_array_equal(clone._sample_tree.tree, buffer._sample_tree.tree)
    assert clone.stats() == buffer.stats()


def test_sb3_dqn_trains_with_it():
    model = DQN(
        "MlpPolicy",
        "CartPole-v1",
        buffer_size=500,
        learning_starts=50,
        train_freq=4,
        replay_buffer_class=PrioritizedReplayBuffer,
        replay_buffer_kwargs={"seed": 0},
        seed=0,
    )
    model.learn(200)
    assert model.replay_buffer.stats()["buffer/size"] == 200


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(alpha=-0.5), "alpha"),
        (dict(epsilon=0.0), "epsilon"),
        (dict(beta0=-0.1), "beta0"),
        (dict(importance_sampling=None), "importance_sampling"),
        (dict(optimize_memory_usage=True, handle_timeout_termination=False), "optimize_memory_usage"),
        (dict(buffer_size=0), "buffer_size"),
    ],
)
def test_bad_hyperparameters(kwargs, name):
    kwargs.setdefault("buffer_size", 10)
    with pytest.raises(ValueError, match=name):
        PrioritizedReplayBuffer(observation_space=OBS_SPACE, action_space=ACTION_SPACE, **kwargs)


def test_sampled_indices_are_trusted_read_only_and_others_still_checked(feeder):
    buffer = make(feeder)
    feeder.add_many(buffer, np.zeros(4))
    samples = buffer.sample(6)
    assert not samples.indices.flags.writeable  # so the unchecked array cannot be altered in place
    with pytest.raises(ValueError, match="read-only"):
        samples.indices[0] = 99
    buffer.update_priorities(samples.indices, np.ones(6))  # the sampled array itself: no range check
    out_of_range = samples.indices.copy()
    out_of_range[0] = 99
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 4\)"):
        buffer.update_priorities(out_of_range, np.ones(6))
    buffer.reset()
    feeder.add_many(buffer, np.zeros(2))
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 2\)"):  # reset forgets the array
        buffer.update_priorities(samples.indices, np.ones(6))
