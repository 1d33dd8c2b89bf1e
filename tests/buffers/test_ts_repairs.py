"""Options that repair the TS buffer's mechanisms (docs/replay_buffer.md, "Repairs"), with hand-computed
expectations."""

import numpy as np
from buffer_helpers import make_ts_buffer

make = make_ts_buffer


# ---------------------------------------------------------------- admission only under memory pressure
def test_admit_all_until_full_keeps_every_transition_while_the_er_has_room(feeder):
    """ER 20, K 10, ratio 0.7: the first two flushes fit (0 + 10 <= 20, 10 + 10 <= 20) and admit all 10;
    the third does not (20 + 10 > 20) and admits round(0.7 * 10) = 7 by eq. (4), evicting 7."""
    buffer = make(feeder, buffer_size=20, ts_size=10, use_refresh=False, admit_all_until_full=True)
    feeder.add_many(buffer, np.arange(10.0))
    assert (buffer.n_admitted, buffer.n_discarded) == (10, 0)
    feeder.add_many(buffer, np.arange(10.0))
    assert (buffer.n_admitted, buffer.n_discarded, buffer.n_evicted) == (20, 0, 0)
    feeder.add_many(buffer, np.arange(10.0))
    assert (buffer.n_admitted, buffer.n_discarded, buffer.n_evicted) == (27, 3, 7)


def test_admit_all_until_full_selects_once_a_flush_would_overflow(feeder):
    """ER 15, K 10: the second flush (10 + 10 > 15) already selects: 7 of 10, 5 into free slots, 2 evicted."""
    buffer = make(feeder, buffer_size=15, ts_size=10, use_refresh=False, admit_all_until_full=True)
    feeder.add_many(buffer, np.arange(20.0))
    assert (buffer.n_admitted, buffer.n_discarded, buffer.n_evicted) == (17, 3, 2)


def test_admit_all_until_full_gives_thinning_unit_weights(feeder):
    buffer = make(
        feeder, buffer_size=40, ts_size=10, use_refresh=False, admit_all_until_full=True,
        admission_mode="thinning",
    )  # fmt: skip
    feeder.add_many(buffer, np.arange(20.0))
    assert buffer.n_admitted == 20
    np.testing.assert_array_equal(buffer._inverse_admission[:20], np.ones(20))
    np.testing.assert_allclose(buffer.sample(8).weights.numpy(), 1.0)


def test_admit_all_until_full_is_off_by_default(feeder):
    buffer = make(feeder, buffer_size=40, ts_size=10, use_refresh=False)
    feeder.add_many(buffer, np.arange(10.0))
    assert (buffer.n_admitted, buffer.n_discarded) == (7, 3)


def test_admit_all_until_full_matches_no_value_admission_while_the_er_has_room(feeder):
    """Until the ER is full both admit everything and draw nothing for it: same ER, same draws."""
    buffers = [
        make(feeder, buffer_size=64, ts_size=8, admit_all_until_full=True),
        make(feeder, buffer_size=64, ts_size=8, use_value_admission=False),
    ]
    sigmas = np.random.default_rng(0).normal(size=48)
    for buffer in buffers:
        feeder.next_id = 0
        feeder.add_many(buffer, sigmas)
    first, second = (buffer.sample(16) for buffer in buffers)
    np.testing.assert_array_equal(first.indices, second.indices)
    np.testing.assert_array_equal(feeder.stored_ids(buffers[0]), feeder.stored_ids(buffers[1]))
    np.testing.assert_array_equal(buffers[0]._priority, buffers[1]._priority)


# ------------------------------------------------------------ age-aware eviction (eq. (5) + lambda age / L)
def _age_buffer(feeder, **kwargs):
    """ER 20 (L = 20 adds), K 10, everything admitted, no FIFO share: eviction is eq. (5) alone."""
    kwargs = dict(
        buffer_size=20, ts_size=10, admission_ratio=1.0, eviction_fifo_fraction=0.0, use_refresh=False,
        admission_exponent=1.0, admission_offset=0.0, eviction_offset=0.0,
    ) | kwargs  # fmt: skip
    return make(feeder, **kwargs)


def test_eviction_age_weight_multiplies_eq5_by_e_to_the_lambda_per_fifo_lifetime(feeder):
    """Equal |sigma| = 1: eq. (5)'s numerators are all exp(-1), so the leaves' ratios are the age factor
    alone, exp(lambda (birth_j - birth_i) / 20); with |sigma| 0 and 2, exp(-0 + 2) on top."""
    buffer = _age_buffer(feeder, eviction_age_weight=np.log(2.0))
    feeder.add_many(buffer, np.ones(20))  # births 1..20 in slots 0..19
    leaves = np.asarray(buffer._eviction_tree.leaves[:20])
    np.testing.assert_allclose(leaves[0] / leaves[19], 2.0 ** (19 / 20))
    np.testing.assert_allclose(leaves[:-1] / leaves[1:], 2.0 ** (1 / 20))
    fresh = type(feeder)()
    other = _age_buffer(fresh, eviction_age_weight=np.log(2.0))
    fresh.add_many(other, [0.0] + [1.0] * 18 + [2.0])
    leaves = np.asarray(other._eviction_tree.leaves[:20])
    np.testing.assert_allclose(leaves[0] / leaves[19], np.exp(-0.0 + 2.0) * 2.0 ** (19 / 20))


def test_eviction_age_weight_zero_is_the_papers_eq5(feeder):
    sigmas = np.linspace(0.0, 2.0, 20)
    buffer = _age_buffer(feeder)
    feeder.add_many(buffer, sigmas)
    leaves = np.asarray(buffer._eviction_tree.leaves[:20])
    np.testing.assert_array_equal(leaves, np.exp(-(sigmas.astype(np.float32).astype(np.float64))))


def test_a_large_eviction_age_weight_evicts_the_oldest_first_and_rebases_without_underflow(feeder):
    """lambda 2000 per lifetime of 20 adds: each add is 100 nats less evictable than the one before, so
    eq. (5)'s priorities (|sigma| up to 3) cannot outweigh one add of age: the draws are FIFO. After 120
    adds the newest log-odds are 12,000 nats below the first: the leaves were rebased, not underflowed."""
    buffer = _age_buffer(feeder, eviction_age_weight=2000.0)
    sigmas = np.random.default_rng(1).uniform(0.0, 3.0, size=120)
    feeder.add_many(buffer, sigmas)
    assert buffer.n_evicted == 100
    np.testing.assert_array_equal(np.sort(feeder.stored_ids(buffer)), np.arange(100, 120))
    leaves = np.asarray(buffer._eviction_tree.leaves[:20])
    assert buffer._eviction_shift < -10_000 and np.isfinite(leaves).all() and (leaves > 0).sum() >= 6


def test_eviction_age_weight_rejects_negative_values(feeder):
    import pytest

    with pytest.raises(ValueError, match="eviction_age_weight"):
        make(feeder, eviction_age_weight=-0.1)


def test_eviction_age_weight_changes_nothing_until_the_er_is_full(feeder):
    """The age term only enters eq. (5)'s draws, which happen only when a flush must evict: before that the
    ER, its priorities and the training batches are the paper's (so CartPole's 1e5 ER, never full in 50k
    steps, gives the same run with and without it)."""
    buffers = [make(feeder, buffer_size=64, ts_size=8, admit_all_until_full=True, eviction_age_weight=w)
               for w in (0.0, 3.0)]  # fmt: skip
    sigmas = np.random.default_rng(2).normal(size=64)
    for buffer in buffers:
        feeder.next_id = 0
        feeder.add_many(buffer, sigmas)
    assert all(buffer.n_evicted == 0 for buffer in buffers)
    first, second = (buffer.sample(16) for buffer in buffers)
    np.testing.assert_array_equal(first.indices, second.indices)
    np.testing.assert_array_equal(feeder.stored_ids(buffers[0]), feeder.stored_ids(buffers[1]))
    np.testing.assert_array_equal(buffers[0]._priority, buffers[1]._priority)
