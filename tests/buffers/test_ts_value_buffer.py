"""TSValueReplayBuffer: eqs. (3)-(6) against hand-computed values, the flush pipeline (admission, refresh,
eviction), sampling, every ablation switch, n_envs > 1, timeouts, pickling and bad input."""

import copy
import math
import pickle

import numpy as np
import pytest
import torch as th
from buffer_helpers import ACTION_SPACE, OBS_SPACE, make_ts_buffer
from gymnasium import spaces
from scipy.stats import chisquare
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_ranch.buffers import TSValueReplayBuffer
from sb3_ranch.buffers.equations import (
    balanced_priority,
    eviction_probabilities,
    td_priority,
    value_probabilities,
    value_weights,
)

ALL_OFF = dict(
    use_ts_staging=False,
    use_value_admission=False,
    use_value_eviction=False,
    use_balanced_sampling=False,
    use_refresh=False,
)


make = make_ts_buffer


# ---------------------------------------------------------------- the equations, by hand
def test_eq3_priority_from_td_error_by_hand():
    # y = (|sigma| + beta) ** chi with beta = 0.5, chi = 2
    np.testing.assert_allclose(td_priority(np.array([-1.5, 0.5, 0.0]), 0.5, 2.0), [4.0, 1.0, 0.25])


def test_eq4_by_hand():
    # (e_i + beta)^chi = [1, 3], m = [0, 2], phi = e: numerators 1 * ln(e) = 1 and 3 * ln(e + 2)
    numerators = np.array([1.0, 3.0 * math.log(math.e + 2.0)])
    np.testing.assert_allclose(value_weights(np.array([1.0, 3.0]), np.array([0, 2]), math.e), numerators)
    np.testing.assert_allclose(
        value_probabilities(np.array([1.0, 3.0]), np.array([0, 2]), math.e), numerators / numerators.sum()
    )
    assert value_probabilities(np.array([1.0, 3.0]), np.array([0, 2]), math.e)[1] == pytest.approx(
        0.823, abs=1e-3
    )


def test_eq5_by_hand():
    # exp(-eta (y + mu)^w) with eta = 1, w = 2, mu = 0.5 on y = [0, 1, 2]: exp(-0.25), exp(-2.25), exp(-6.25)
    numerators = np.exp([-0.25, -2.25, -6.25])
    np.testing.assert_allclose(
        eviction_probabilities(np.array([0.0, 1.0, 2.0]), 1.0, 2.0, 0.5), numerators / numerators.sum()
    )
    # a softmin: the lowest initial priority is the most likely to go
    assert np.argmax(eviction_probabilities(np.array([3.0, 0.1, 2.0]), 1.0, 1.0, 0.0)) == 1


def test_eq6_by_hand():
    # 1 / (z / (y + eps) + (1 - z) / (n + eps)), z = 0.5, n = 2, eps = 0: 1 / (0.5 + 0.25), 1 / (1/6 + 1/4)
    np.testing.assert_allclose(balanced_priority(np.array([1.0, 3.0]), 2.0, 0.5, 0.0), [4 / 3, 2.4])
    np.testing.assert_allclose(balanced_priority(np.array([1.0, 3.0]), 2.0, 1.0, 0.1), [1.1, 3.1])  # z = 1
    np.testing.assert_allclose(balanced_priority(np.array([1.0, 3.0]), 2.0, 0.0, 0.1), [2.1, 2.1])  # z = 0


# ---------------------------------------------------------------- flush: eq. (3) evaluation and admission
def test_flush_evaluates_exactly_the_staged_transitions(feeder):
    buffer = make(
        feeder,
        ts_size=6,
        use_refresh=False,
        use_value_admission=False,
        admission_offset=0.5,
        admission_exponent=2.0,
    )
    ids = feeder.add_many(buffer, [-1.5, 0.5, 0.0, 1.0, 2.0])
    assert buffer.n_staged == 5 and buffer.stats()["buffer/size"] == 0 and feeder.calls == []
    ids = np.concatenate([ids, feeder.add(buffer, 3.0)])  # the sixth add fills the TS: flush
    assert len(feeder.calls) == 1
    np.testing.assert_array_equal(feeder.calls[0], ids)
    assert buffer.n_staged == 0 and buffer.n_flushes == 1
    np.testing.assert_array_equal(feeder.stored_ids(buffer), ids)
    expected = (np.abs([-1.5, 0.5, 0.0, 1.0, 2.0, 3.0]) + 0.5) ** 2.0  # eq. (3) -> priority, by hand
    np.testing.assert_allclose(buffer._priority[:6], expected)
    np.testing.assert_allclose(buffer._initial_priority[:6], expected)
    assert (buffer._counts[:6] == 0).all()


def test_admission_keeps_the_ratio_and_discards_the_rest(feeder):
    buffer = make(feeder, buffer_size=100, ts_size=10, use_refresh=False)
    feeder.add_many(buffer, np.arange(20.0))
    stats = buffer.stats()
    assert stats["buffer/admitted"] == 14 and stats["buffer/size"] == 14 and buffer.n_discarded == 6
    assert stats["buffer/ts_flushes"] == 2


def test_admission_follows_eq4(feeder):
    # 1 of 4 admitted (ratio 0.25): P(admit i) = p(i) of eq. (4) with m_i = 0
    buffer = make(feeder, ts_size=4, admission_ratio=0.25, admission_offset=0.5, admission_exponent=1.0)
    priority = td_priority(np.array([0.0, 0.5, 1.5, 3.5]), 0.5, 1.0)  # [0.5, 1, 2, 4]
    picks = np.concatenate([buffer._select_admitted(priority)[0] for _ in range(5000)])
    assert picks.size == 5000
    expected = value_probabilities(priority, np.zeros(4), math.e) * picks.size
    assert chisquare(np.bincount(picks, minlength=4), expected).pvalue > 1e-4


def test_admission_without_replacement_prefers_high_td_errors(feeder):
    buffer = make(feeder, ts_size=10, admission_ratio=0.5, admission_exponent=2.0)
    priority = td_priority(np.array([0.0] * 5 + [10.0] * 5), 0.01, 2.0)
    for _ in range(50):
        picked, _ = buffer._select_admitted(priority)
        assert picked.size == 5 and np.unique(picked).size == 5
    assert (picked >= 5).mean() == 1.0  # (10.01/0.01)^2 = 1e6 times likelier


# ---------------------------------------------------------------- refresh
def test_refresh_reevaluates_er_samples_with_the_current_hook(feeder):
    buffer = make(feeder, buffer_size=40, ts_size=10, admission_ratio=1.0, refresh_size=4)
    feeder.add_many(buffer, np.linspace(0.1, 1.0, 10))  # first flush: ER was empty, nothing to refresh
    assert len(feeder.calls) == 1 and buffer.n_refreshed == 0
    feeder.td_factor = 10.0  # "the network changed"
    feeder.add_many(buffer, np.linspace(0.1, 1.0, 10))
    assert len(feeder.calls) == 3 and buffer.n_refreshed == 4  # staged + refreshed, two hook calls
    refreshed_ids = feeder.calls[2]
    assert refreshed_ids.size == 4 and np.unique(refreshed_ids).size == 4 and (refreshed_ids < 10).all()
    slots = refreshed_ids  # first 10 ids sit in slots 0..9
    sigma = buffer.observations[slots, 0, 1] * 10.0
    expected = td_priority(sigma, buffer.config.admission_offset, buffer.config.admission_exponent)
    np.testing.assert_allclose(buffer._priority[slots], expected)
    np.testing.assert_allclose(buffer._initial_priority[slots], expected)  # re-admitted: new initial priority
    untouched = np.setdiff1d(np.arange(10), slots)
    np.testing.assert_allclose(
        buffer._priority[untouched], td_priority(buffer.observations[untouched, 0, 1], 0.01, 0.6)
    )


def test_refresh_draws_by_eq4_including_selection_counts(feeder):
    buffer = make(
        feeder,
        buffer_size=8,
        ts_size=4,
        admission_ratio=1.0,
        refresh_size=1,
        count_offset=1.5,
        use_balanced_sampling=False,
    )
    feeder.add_many(buffer, [0.0, 1.0, 2.0, 3.0])
    buffer.update_priorities(
        np.array([0, 0, 0, 1, 3]), np.array([9.0, 9.0, 0.0, 1.0, 3.0])
    )  # m = [3, 1, 0, 1]
    np.testing.assert_array_equal(buffer._counts[:4], [3, 1, 0, 1])
    priority = buffer._priority[:4].copy()
    np.testing.assert_allclose(
        priority, td_priority(np.array([0.0, 1.0, 2.0, 3.0]), 0.01, 0.6)
    )  # last TD wins
    np.testing.assert_allclose(
        buffer._refresh_tree.leaves[:4], priority * np.log(1.5 + np.array([3, 1, 0, 1]))
    )
    feeder.calls.clear()
    for _ in range(2000):
        buffer._refresh()  # the hook returns the same sigma, so the distribution stays put
    picks = np.concatenate(feeder.calls)
    expected = value_probabilities(priority, np.array([3, 1, 0, 1]), 1.5) * picks.size
    assert chisquare(np.bincount(picks, minlength=4), expected).pvalue > 1e-4


# ---------------------------------------------------------------- eviction
def test_eviction_fills_free_slots_first_then_counts_evictions(feeder):
    buffer = make(feeder, buffer_size=20, ts_size=10, admission_ratio=1.0, use_refresh=False)
    feeder.add_many(buffer, np.ones(20))
    assert buffer.stats()["buffer/evicted"] == 0 and buffer.full
    feeder.add_many(buffer, np.ones(10))
    assert buffer.stats()["buffer/evicted"] == 10 and buffer.stats()["buffer/size"] == 20


# eq. (5) through the flush on a full ER: tests/buffers/test_ts_eviction.py


@pytest.mark.parametrize(("fifo_fraction", "survives"), [(0.0, True), (0.2, False)])
def test_fifo_guard_stops_the_er_freezing(feeder, fifo_fraction, survives):
    buffer = make(
        feeder,
        buffer_size=40,
        ts_size=10,
        admission_ratio=1.0,
        eviction_fifo_fraction=fifo_fraction,
        eviction_scale=5.0,
        use_refresh=False,
    )
    feeder.add_many(buffer, [50.0] + [0.0] * 39)  # id 0: huge initial priority, softmin never picks it
    for _ in range(21):  # 21 flushes x 2 FIFO slots > 40 slots: the cursor passes every slot once
        feeder.add_many(buffer, np.zeros(10))
    assert (0 in feeder.stored_ids(buffer)) is survives


def test_without_value_eviction_overwrites_in_fifo_order(feeder):
    buffer = make(
        feeder, buffer_size=20, ts_size=10, admission_ratio=1.0, use_value_eviction=False, use_refresh=False
    )
    feeder.add_many(buffer, np.arange(30.0))
    np.testing.assert_array_equal(feeder.stored_ids(buffer), np.r_[20:30, 10:20])


# ---------------------------------------------------------------- sampling and priority updates
def test_balanced_sampling_follows_eq6(feeder):
    buffer = make(
        feeder,
        buffer_size=8,
        ts_size=8,
        admission_ratio=1.0,
        balance_weight=0.3,
        balance_epsilon=0.05,
        use_refresh=False,
    )
    feeder.add_many(buffer, np.zeros(8))
    buffer.update_priorities(np.arange(8), np.array([0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]))
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(60)])
    priority = buffer._priority[:8]
    assert buffer._mean_ref == pytest.approx(priority.mean())
    pp = balanced_priority(priority, priority.mean(), 0.3, 0.05)  # eq. (6) by the formula
    assert chisquare(np.bincount(draws, minlength=8), pp / pp.sum() * draws.size).pvalue > 1e-4


def test_samples_are_consistent_and_update_priorities_counts_duplicates(feeder):
    buffer = make(feeder, buffer_size=30, ts_size=10)
    feeder.add_many(buffer, np.linspace(0, 3, 30))
    samples = buffer.sample(64)
    feeder.check_samples(buffer, samples)
    counts_before = buffer._counts.copy()
    buffer.update_priorities(samples.indices, np.ones(64))
    np.testing.assert_array_equal(buffer._counts - counts_before, np.bincount(samples.indices, minlength=30))
    assert np.all(buffer._priority[samples.indices] == td_priority(np.ones(1), 0.01, 0.6))
    assert buffer.stats()["buffer/sample_age_mean"] > 0


def test_importance_weights(feeder):
    buffer = make(
        feeder,
        buffer_size=8,
        ts_size=8,
        admission_ratio=1.0,
        importance_sampling=True,
        beta0=0.4,
        use_refresh=False,
    )
    feeder.add_many(buffer, np.arange(8.0))
    buffer.set_training_progress(0.5)
    assert buffer.beta == pytest.approx(0.7)
    samples = buffer.sample(16)
    pp = buffer._sample_tree.leaves
    weights = (8 * pp[samples.indices] / pp.sum()) ** -0.7
    np.testing.assert_allclose(samples.weights[:, 0].numpy(), weights / weights.max(), rtol=1e-6)


def test_weights_are_ones_without_importance_sampling(feeder):
    buffer = make(feeder, ts_size=10)
    feeder.add_many(buffer, np.arange(10.0))
    assert (buffer.sample(32).weights == 1).all()


def test_sample_before_the_first_flush_flushes_the_partial_ts(feeder):
    buffer = make(feeder, buffer_size=100, ts_size=20)
    feeder.add_many(buffer, np.ones(10))
    samples = buffer.sample(4)
    assert buffer.n_flushes == 1 and buffer.stats()["buffer/size"] == 7  # round(0.7 * 10)
    feeder.check_samples(buffer, samples)


# ---------------------------------------------------------------- ablations
def test_all_switches_off_is_sb3_uniform_replay(feeder):
    ours = TSValueReplayBuffer(24, OBS_SPACE, ACTION_SPACE, device="cpu", seed=0, **ALL_OFF)  # no hook needed
    sb3 = ReplayBuffer(24, OBS_SPACE, ACTION_SPACE, device="cpu")
    twin = type(feeder)()
    for sigma in np.arange(37.0):
        feeder.add(ours, sigma, done=sigma % 7 == 0, truncated=sigma % 14 == 0)
        twin.add(sb3, sigma, done=sigma % 7 == 0, truncated=sigma % 14 == 0)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(ours, name), getattr(sb3, name))
    assert (ours.pos, ours.full, ours.size()) == (sb3.pos, sb3.full, sb3.size())
    draws = np.concatenate([ours.sample(1000).indices for _ in range(24)])
    assert chisquare(np.bincount(draws, minlength=24)).pvalue > 1e-4
    assert ours.n_flushes == 0


def test_staging_alone_is_delayed_fifo_uniform_replay(feeder):
    off_but_staging = {**ALL_OFF, "use_ts_staging": True}
    buffer = TSValueReplayBuffer(
        20, OBS_SPACE, ACTION_SPACE, device="cpu", seed=0, ts_size=5, **off_but_staging
    )
    feeder.add_many(buffer, np.zeros(24))
    assert buffer.n_staged == 4 and buffer.stats()["buffer/size"] == 20
    np.testing.assert_array_equal(feeder.stored_ids(buffer), np.arange(20))  # all admitted, in order
    feeder.add_many(buffer, np.zeros(6))
    np.testing.assert_array_equal(feeder.stored_ids(buffer), np.r_[20:30, 10:20])  # FIFO overwrite
    assert feeder.calls == []  # nothing reads TD errors: no hook needed
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(20)])
    assert chisquare(np.bincount(draws, minlength=20)).pvalue > 1e-4


def test_without_staging_transitions_go_straight_to_the_er(feeder):
    buffer = make(feeder, buffer_size=20, ts_size=5, use_ts_staging=False, refresh_size=2)
    feeder.add_many(buffer, np.arange(3.0))
    assert buffer.stats()["buffer/size"] == 3 and buffer.n_staged == 0 and feeder.calls == []
    stats = buffer.stats()  # maximum priority until trained on (recorded at the next sample or refresh)
    assert stats["buffer/priority_mean"] == stats["buffer/priority_max"] == 1.0
    feeder.add_many(buffer, np.arange(2.0))  # 5 adds: the periodic refresh runs (refresh only)
    assert buffer.n_refreshed == 2 and len(feeder.calls) == 1 and buffer.n_discarded == 0
    feeder.add_many(buffer, np.arange(20.0))
    np.testing.assert_array_equal(np.sort(feeder.stored_ids(buffer)), np.arange(5, 25))  # FIFO


def test_without_value_admission_everything_is_admitted(feeder):
    buffer = make(feeder, buffer_size=50, ts_size=10, use_value_admission=False)
    feeder.add_many(buffer, np.arange(20.0))
    assert buffer.stats()["buffer/admitted"] == 20 and buffer.n_discarded == 0


def test_without_balanced_sampling_sampling_is_uniform(feeder):
    buffer = make(
        feeder,
        buffer_size=10,
        ts_size=10,
        admission_ratio=1.0,
        use_balanced_sampling=False,
        use_refresh=False,
    )
    feeder.add_many(buffer, [0.0] * 9 + [100.0])
    assert buffer._sample_tree is None
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(20)])
    assert chisquare(np.bincount(draws, minlength=10)).pvalue > 1e-4


def test_without_refresh_the_hook_runs_once_per_flush(feeder):
    buffer = make(feeder, buffer_size=20, ts_size=5, use_refresh=False)
    feeder.add_many(buffer, np.ones(30))
    assert len(feeder.calls) == 6 and buffer.n_refreshed == 0 and buffer._refresh_tree is None


# ---------------------------------------------------------------- layout: n_envs, timeouts
def test_n_envs_3(feeder3):
    buffer = make(feeder3, buffer_size=60, ts_size=12)
    assert (buffer.ts_rows, buffer.ts_size, buffer.capacity) == (4, 12, 60)
    for _ in range(30):
        feeder3.add(buffer, sigma=np.array([0.1, 1.0, 3.0]))
    assert buffer.n_flushes == 7 and len(feeder3.calls[0]) == 12
    samples = buffer.sample(128)
    feeder3.check_samples(buffer, samples)
    rows, envs = samples.indices // 3, samples.indices % 3
    np.testing.assert_array_equal(samples.observations[:, 0].numpy(), buffer.observations[rows, envs, 0])
    buffer.update_priorities(samples.indices, np.zeros(128))


@pytest.mark.parametrize("handle_timeouts", [True, False])
def test_timeouts_through_the_ts(feeder, handle_timeouts):
    buffer = TSValueReplayBuffer(
        10,
        OBS_SPACE,
        ACTION_SPACE,
        device="cpu",
        seed=0,
        ts_size=4,
        handle_timeout_termination=handle_timeouts,
        admission_ratio=1.0,
    )
    buffer.attach_td_error_fn(feeder.td_errors)
    for step in range(8):
        feeder.add(buffer, 1.0, done=True, truncated=step % 2 == 0)
    samples = buffer.sample(200)
    ids = samples.observations[:, 0].numpy()
    truncated = ids % 2 == 0
    expected_done = np.where(truncated & handle_timeouts, 0.0, 1.0)
    np.testing.assert_array_equal(samples.dones[:, 0].numpy(), expected_done)


# ---------------------------------------------------------------- pickling, seeding
def test_pickle_round_trip_keeps_everything_but_the_hook(feeder):
    buffer = make(feeder, buffer_size=30, ts_size=10)
    feeder.add_many(buffer, np.linspace(0, 2, 47))  # 4 flushes, 7 staged
    buffer.update_priorities(buffer.sample(16).indices, np.arange(16.0))
    clone = pickle.loads(pickle.dumps(buffer))
    assert clone._td_error_fn is None and buffer._td_error_fn is not None
    for name in ("_priority", "_initial_priority", "_counts", "_birth", "observations", "rewards"):
        np.testing.assert_array_equal(getattr(clone, name), getattr(buffer, name))
    np.testing.assert_array_equal(clone._ts.observations, buffer._ts.observations)
    assert clone.n_staged == buffer.n_staged == 7 and clone.stats() == buffer.stats()
    np.testing.assert_array_equal(clone._sample_tree.tree, buffer._sample_tree.tree)
    np.testing.assert_array_equal(clone.sample(32).indices, buffer.sample(32).indices)  # RNG state too
    with pytest.raises(RuntimeError, match="attach_td_error_fn"):
        feeder.add_many(clone, np.zeros(3))  # the flush needs the hook
    clone.attach_td_error_fn(feeder.td_errors)
    clone.flush()
    assert copy.deepcopy(buffer)._td_error_fn is None


def test_seeding(feeder):
    def draws(seed):
        fresh = type(feeder)()
        buffer = make(fresh, ts_size=10, seed=seed)
        fresh.add_many(buffer, np.linspace(0, 1, 30))
        return buffer.sample(20).indices

    np.testing.assert_array_equal(draws(3), draws(3))
    assert not np.array_equal(draws(3), draws(4))
    np.random.seed(7)  # noqa: NPY002  (seed=None: drawn from NumPy's global RNG, which SB3's set_random_seed seeds
    first = TSValueReplayBuffer(10, OBS_SPACE, ACTION_SPACE).seed
    np.random.seed(7)  # noqa: NPY002
    assert TSValueReplayBuffer(10, OBS_SPACE, ACTION_SPACE).seed == first


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(ts_size=0), "ts_size"),
        (dict(ts_size=41), "ts_size"),
        (dict(ts_size=2.0), "ts_size"),
        (dict(admission_ratio=0.0), "admission_ratio"),
        (dict(admission_ratio=1.2), "admission_ratio"),
        (dict(admission_exponent=-0.1), "admission_exponent"),
        (dict(admission_offset=-1e-3), "admission_offset"),
        (dict(count_offset=1.0), "count_offset"),
        (dict(eviction_scale=-1.0), "eviction_scale"),
        (dict(eviction_exponent=-2.0), "eviction_exponent"),
        (dict(eviction_offset=-0.5), "eviction_offset"),
        (dict(eviction_fifo_fraction=1.5), "eviction_fifo_fraction"),
        (dict(balance_weight=-0.1), "balance_weight"),
        (dict(balance_weight=1.1), "balance_weight"),
        (dict(balance_epsilon=0.0), "balance_epsilon"),
        (dict(refresh_size=0), "refresh_size"),
        (dict(beta0=1.5), "beta0"),
        (dict(importance_sampling="yes"), "importance_sampling"),
        (dict(use_refresh=1), "use_refresh"),
        (dict(admission_ratio=float("nan")), "admission_ratio"),
        (dict(optimize_memory_usage=True, handle_timeout_termination=False), "optimize_memory_usage"),
        (dict(seed=-1), "seed"),
        (dict(n_envs=0), "n_envs"),
        (dict(ts_sise=10), "ts_sise"),
    ],
)
def test_bad_hyperparameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        TSValueReplayBuffer(40, OBS_SPACE, ACTION_SPACE, **kwargs)


def test_dict_observations_are_refused():
    dict_space = spaces.Dict({"a": OBS_SPACE})
    with pytest.raises(ValueError, match="observation_space"):
        TSValueReplayBuffer(40, dict_space, ACTION_SPACE)


def test_bad_calls(feeder):
    buffer = make(feeder, ts_size=5)
    with pytest.raises(ValueError, match="empty"):
        buffer.sample(4)
    feeder.add_many(buffer, np.ones(5))
    with pytest.raises(ValueError, match="same length"):
        buffer.update_priorities(np.array([0, 1]), np.array([1.0]))
    with pytest.raises(ValueError, match="indices must lie"):
        buffer.update_priorities(np.array([4]), np.array([1.0]))  # only 4 stored (round(0.7 * 5))
    with pytest.raises(ValueError, match="finite"):
        buffer.update_priorities(np.array([0]), np.array([np.inf]))
    with pytest.raises(ValueError, match="batch_size"):
        buffer.sample(0)
    with pytest.raises(ValueError, match="fraction_done"):
        buffer.set_training_progress(1.5)
    buffer.attach_td_error_fn(lambda samples: np.zeros(3))
    with pytest.raises(ValueError, match="5 finite values"):
        feeder.add_many(buffer, np.ones(5))
    buffer.attach_td_error_fn(None)
    with pytest.raises(RuntimeError, match="attach_td_error_fn"):
        feeder.add_many(buffer, np.ones(5))
    with pytest.raises(ValueError, match="callable"):
        buffer.attach_td_error_fn(3)


def test_stats_keys(feeder):
    buffer = make(feeder, ts_size=10)
    feeder.add_many(buffer, np.linspace(0, 1, 35))
    buffer.sample(8)
    stats = buffer.stats()
    assert set(stats) == {
        "buffer/size",
        "buffer/ts_flushes",
        "buffer/admitted",
        "buffer/evicted",
        "buffer/refreshed",
        "buffer/priority_mean",
        "buffer/priority_max",
        "buffer/sample_age_mean",
    }
    assert all(isinstance(v, float) for v in stats.values())
    assert stats["buffer/priority_mean"] == pytest.approx(buffer._priority[: buffer._count].mean())
    assert stats["buffer/priority_max"] == buffer._priority[: buffer._count].max()


def test_sampling_tree_is_rebuilt_only_when_the_mean_priority_drifts(feeder):
    buffer = make(feeder, buffer_size=100, ts_size=10, use_refresh=False)
    feeder.add_many(buffer, np.ones(100))
    buffer.sample(8)
    rebuilds = buffer.n_rebuilds
    samples = buffer.sample(8)
    buffer.update_priorities(samples.indices[:1], np.ones(1) * 1.01)  # mean moves far below 5 %
    buffer.sample(8)
    assert buffer.n_rebuilds == rebuilds
    buffer.update_priorities(np.arange(50), np.full(50, 20.0))  # mean priority x ~3
    buffer.sample(8)
    assert buffer.n_rebuilds == rebuilds + 1
    assert buffer._mean_ref == pytest.approx(buffer._priority[: buffer._count].mean())
    pp = balanced_priority(buffer._priority[:70], buffer._mean_ref, 0.5, 0.01)
    np.testing.assert_allclose(buffer._sample_tree.leaves[:70], pp)


def test_reset_empties_everything(feeder):
    buffer = make(feeder, buffer_size=20, ts_size=5)
    feeder.add_many(buffer, np.ones(23))
    buffer.reset()
    assert buffer.n_staged == 0 and buffer.size() == 0 and buffer.stats()["buffer/admitted"] == 0
    assert (
        buffer._sample_tree.total == 0
        and buffer._refresh_tree.total == 0
        and buffer._eviction_tree.total == 0
    )
    feeder.add_many(buffer, np.ones(5))
    assert buffer.stats()["buffer/size"] == 4


def test_sb3_dqn_trains_with_it_and_extend_after_reload(tmp_path):
    from stable_baselines3 import DQN

    model = DQN(
        "MlpPolicy",
        "CartPole-v1",
        buffer_size=400,
        learning_starts=50,
        train_freq=4,
        seed=0,
        replay_buffer_class=TSValueReplayBuffer,
        replay_buffer_kwargs={"seed": 0, "ts_size": 32},
    )

    def td_errors(samples):  # eq. (3) with the double-DQN target, as IDDQN computes it
        with th.no_grad():
            next_actions = model.q_net(samples.next_observations).argmax(dim=1, keepdim=True)
            next_q = model.q_net_target(samples.next_observations).gather(1, next_actions)
            target = samples.rewards + (1 - samples.dones) * model.gamma * next_q
            return (
                (target - model.q_net(samples.observations).gather(1, samples.actions.long()))
                .squeeze(1)
                .numpy()
            )

    model.replay_buffer.attach_td_error_fn(td_errors)
    model.learn(300)
    stats = model.replay_buffer.stats()
    assert stats["buffer/ts_flushes"] >= 8 and stats["buffer/refreshed"] > 0
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    model.load_replay_buffer(tmp_path / "buffer.pkl")
    old = model.replay_buffer
    assert old._td_error_fn is None and old.stats() == stats
    old.attach_td_error_fn(td_errors)
    count = old._count
    old.extend(
        old.observations[:64],
        old.next_observations[:64],
        old.actions[:64],
        old.rewards[:64],
        old.dones[:64],
        [[{}]] * 64,
    )  # SB3's own save/load test extends a reloaded buffer
    assert old.stats()["buffer/ts_flushes"] == stats["buffer/ts_flushes"] + 2 and old._count > count
