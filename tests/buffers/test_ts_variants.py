"""Variants of the TS buffer beside the paper's reading (docs/replay_buffer.md, "Variants"): unbiased
thinning admission (known inclusion probabilities, ``1 / pi`` in the loss weights) and value-based eviction
only (admit all, eq. (5) when evicting)."""

import numpy as np
import pytest
from buffer_helpers import make_ts_buffer
from scipy.stats import binomtest, chisquare

from sb3_ranch.buffers.equations import td_priority, thinning_probabilities

THINNING = dict(admission_mode="thinning", admission_offset=0.0, admission_exponent=1.0)


make = make_ts_buffer


# ---------------------------------------------------------------- the inclusion probabilities
def test_thinning_probabilities_by_hand():
    # y = [0.1, 1, 2, 4], sum pi = 2, pi_min = 0.2: 0.1 c < 0.2 (floor) and 4 c > 1 (saturated), so
    # 0.2 + c + 2 c + 1 = 2 -> c = 0.8 / 3
    c = 0.8 / 3
    expected = [0.2, c, 2 * c, 1.0]
    np.testing.assert_allclose(thinning_probabilities(np.array([0.1, 1.0, 2.0, 4.0]), 2.0, 0.2), expected)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("floor", [0.01, 0.1, 0.5])
def test_thinning_probabilities_meet_the_target_sum_and_bounds(seed, floor):
    rng = np.random.default_rng(seed)
    sigma = rng.standard_cauchy(256)  # heavy-tailed TD errors, as early in training
    sigma[:20] = 0.0
    y = td_priority(sigma, 0.0, 0.6)  # zero priorities included
    pi = thinning_probabilities(y, 0.7 * 256, floor)
    assert pi.sum() == pytest.approx(0.7 * 256, rel=1e-12)
    assert pi.min() >= floor and pi.max() <= 1.0
    order = np.argsort(y, kind="stable")
    assert (np.diff(pi[order]) >= 0).all()  # larger priority, larger chance
    inner = (pi > floor) & (pi < 1.0)  # proportional to y between the clips
    np.testing.assert_allclose(pi[inner] / y[inner], (pi[inner] / y[inner])[0])


def test_thinning_probabilities_edge_cases():
    np.testing.assert_allclose(thinning_probabilities(np.ones(7), 4.9, 0.1), 0.7)  # equal y: equal pi
    np.testing.assert_allclose(thinning_probabilities(np.zeros(4), 2.0, 0.1), 0.5)  # no information
    # 2 positive priorities saturate; the 2 zero ones carry the rest
    np.testing.assert_allclose(
        thinning_probabilities(np.array([0.0, 0.0, 1.0, 3.0]), 3.0, 0.1), [0.5, 0.5, 1, 1]
    )
    np.testing.assert_allclose(thinning_probabilities(np.array([1.0, 2.0]), 2.0, 0.1), 1.0)  # ratio 1


# ---------------------------------------------------------------- thinning inside the buffer
def test_thinning_admits_each_transition_with_its_probability(feeder):
    """Over many real flushes the admission frequency of each staged position is its pi (binomial tests)."""
    sigmas = np.array([0.0, 0.05, 0.2, 0.5, 1.0, 3.0])
    n_flushes = 3000
    buffer = make(
        feeder,
        buffer_size=sigmas.size * n_flushes,
        ts_size=sigmas.size,
        use_refresh=False,
        admission_ratio=0.5,
        admission_min_probability=0.1,
        **THINNING,
    )
    pi = thinning_probabilities(np.abs(sigmas), 0.5 * sigmas.size, 0.1)
    assert 0.1 == pi[0] < pi[3] < pi[-1] == 1.0  # the floor, the proportional part and a saturated one
    for _ in range(n_flushes):
        feeder.add_many(buffer, sigmas)
    stored = feeder.stored_ids(buffer)
    counts = np.bincount(stored % sigmas.size, minlength=sigmas.size)
    for k in range(sigmas.size - 1):
        assert binomtest(int(counts[k]), n_flushes, pi[k]).pvalue > 1e-4, (k, counts[k], pi[k])
    assert counts[-1] == n_flushes
    # admitted on average 0.5 K per flush (not exactly 0.5 K per flush)
    assert buffer.n_admitted == stored.size == pytest.approx(0.5 * sigmas.size * n_flushes, rel=0.02)
    # the stored 1 / pi of every transition is the one of its position
    np.testing.assert_allclose(buffer._inverse_admission[: stored.size], 1.0 / pi[stored % sigmas.size])
    assert buffer._inverse_admission_sum == pytest.approx((1.0 / pi[stored % sigmas.size]).sum())


def test_thinning_weights_are_inverse_probabilities_normalised_over_the_er(feeder):
    buffer = make(feeder, buffer_size=400, ts_size=8, use_balanced_sampling=False, **THINNING)
    feeder.add_many(buffer, np.tile([0.01, 0.1, 0.3, 1.0], 50))
    inverse = buffer._inverse_admission[: buffer._count]
    assert len(np.unique(inverse.round(9))) > 1
    samples = buffer.sample(256)
    feeder.check_samples(buffer, samples)
    expected = inverse[samples.indices] / inverse.mean()  # ER mean of the weights is 1
    np.testing.assert_allclose(samples.weights.numpy().ravel(), expected, rtol=1e-6)


def test_thinning_weights_multiply_the_importance_weights(feeder):
    kwargs = dict(buffer_size=400, ts_size=8, importance_sampling=True, **THINNING)
    buffer = make(feeder, **kwargs)
    feeder.add_many(buffer, np.tile([0.01, 0.1, 0.3, 1.0], 50))
    state = buffer.rng.bit_generator.state
    samples = buffer.sample(64)
    tree = buffer._sample_tree
    is_weights = (buffer._count * tree.get(samples.indices) / tree.total) ** (-buffer.beta)
    inverse = buffer._inverse_admission[: buffer._count]
    expected = is_weights / is_weights.max() * inverse[samples.indices] / inverse.mean()
    np.testing.assert_allclose(samples.weights.numpy().ravel(), expected, rtol=1e-6)
    buffer.rng.bit_generator.state = state  # the same draw without thinning weights: the plain IS weights
    buffer._inverse_admission = None
    np.testing.assert_allclose(
        buffer.sample(64).weights.numpy().ravel(), is_weights / is_weights.max(), rtol=1e-6
    )


def test_thinning_keeps_the_er_weight_sum_through_evictions(feeder):
    buffer = make(feeder, buffer_size=30, ts_size=10, **THINNING)
    feeder.add_many(buffer, np.linspace(0.0, 2.0, 200))
    assert buffer.full and buffer.n_evicted > 0
    assert buffer._inverse_admission_sum == pytest.approx(buffer._inverse_admission.sum(), rel=1e-12)
    assert buffer._inverse_admission.min() >= 1.0  # every slot holds a 1 / pi of a stored transition


def test_thinning_never_leaves_a_sampled_er_empty(feeder):
    buffer = make(feeder, buffer_size=40, ts_size=10, admission_min_probability=0.1, **THINNING)
    feeder.add(buffer, 0.0)  # one staged transition, pi = 0.7: the early flush keeps it even if unlucky
    for seed in range(20):
        buffer.rng = np.random.default_rng(seed)
        assert buffer.sample(4).indices.tolist() == [0, 0, 0, 0]


def test_default_is_the_papers_admission(feeder):
    buffer = make(feeder, buffer_size=100, ts_size=10, use_refresh=False)
    assert buffer.config.admission_mode == "eq4" and buffer._inverse_admission is None
    feeder.add_many(buffer, np.arange(20.0))
    assert buffer.n_admitted == 14  # exactly round(0.7 K) per flush
    assert (buffer.sample(16).weights.numpy() == 1.0).all()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(admission_mode="unbiased"), "admission_mode"),
        (dict(admission_min_probability=0.0), "admission_min_probability"),
        (dict(admission_mode="thinning", admission_min_probability=0.8), "admission_min_probability"),
    ],
)
def test_bad_variant_arguments(feeder, kwargs, name):
    with pytest.raises(ValueError, match=name):
        make(feeder, **kwargs)


# ---------------------------------------------------------------- value-based eviction only
def test_value_eviction_only_admits_everything_and_evicts_low_initial_priorities(feeder):
    """``use_value_admission=False``: the whole TS enters; once full, eq. (5) picks the lowest priorities."""
    buffer = make(
        feeder,
        buffer_size=20,
        ts_size=10,
        use_value_admission=False,
        use_refresh=False,
        eviction_fifo_fraction=0.0,
        eviction_scale=50.0,
    )
    # first 20: ids 0-9 low TD error, ids 10-19 high; then 10 new ones (high) must replace the low ones
    feeder.add_many(buffer, [0.0] * 10 + [2.0] * 10)
    assert buffer.n_admitted == 20 and buffer.n_discarded == 0
    feeder.add_many(buffer, [2.0] * 10)
    assert buffer.n_admitted == 30 and buffer.n_evicted == 10
    assert sorted(feeder.stored_ids(buffer)) == list(range(10, 30))


# ---------------------------------------------------------------- counts that diversify sampling
def test_count_diversified_sampling_draws_by_eq6_over_log_counts(feeder):
    buffer = make(
        feeder,
        buffer_size=4,
        ts_size=4,
        admission_ratio=1.0,
        use_refresh=False,
        count_diversified_sampling=True,
    )
    feeder.add_many(buffer, np.ones(4))
    buffer.update_priorities(np.array([0, 0, 0, 0, 0, 1, 1]), np.ones(7))  # m = [5, 2, 0, 0], equal y
    np.testing.assert_array_equal(buffer._counts[:4], [5, 2, 0, 0])
    state = buffer.rng.bit_generator.state
    draws = np.concatenate([buffer.sample(1000).indices for _ in range(20)])
    expected = 1.0 / np.log(np.e + np.array([5, 2, 0, 0]))  # equal eq. (6) weights, then 1 / log(phi + m)
    assert chisquare(np.bincount(draws, minlength=4), expected / expected.sum() * draws.size).pvalue > 1e-4
    buffer.rng.bit_generator.state = state
    # the IS weights see the same distribution: rarely drawn (much-trained) slots weigh more
    buffer.importance_sampling = True
    samples = buffer.sample(256)
    weights = samples.weights.numpy().ravel()
    assert weights[samples.indices == 0].min() > weights[samples.indices == 3].max()
