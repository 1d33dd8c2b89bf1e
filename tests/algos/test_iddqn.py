"""IDDQN: paper defaults, the TS buffer wiring (seed, TD-error hook, pickling), SB3 fallbacks, ablations."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.buffers import DictReplayBuffer, NStepReplayBuffer, ReplayBuffer
from stable_baselines3.common.envs import BitFlippingEnv

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.buffers import TSValueReplayBuffer

SMALL = {"buffer_size": 2000, "learning_starts": 100, "batch_size": 32}
SWITCHES = (
    "use_ts_staging",
    "use_value_admission",
    "use_value_eviction",
    "use_balanced_sampling",
    "use_refresh",
)


def test_defaults_are_the_papers() -> None:
    model = IDDQN("MlpPolicy", "CartPole-v1")
    assert (model.gamma, model.batch_size, model.learning_rate) == (0.9, 128, 0.006)
    assert (model.tau, model.target_update_interval, model.buffer_size) == (0.01, 2, 100_000)
    hidden = [m.out_features for m in model.q_net.q_net if isinstance(m, th.nn.Linear)][:-1]
    assert hidden == [32, 32]
    assert type(model.replay_buffer) is TSValueReplayBuffer
    assert model.adaptive_target_update and model.target_update_rule.tau_base == 0.01
    config = model.replay_buffer.config  # the mechanisms: the standard suite's choice, not the paper's
    assert config.admit_all_until_full and not config.use_value_eviction
    assert config.use_ts_staging and config.use_value_admission and config.use_balanced_sampling
    # a user's net_arch wins
    assert (
        IDDQN("MlpPolicy", "CartPole-v1", buffer_size=100, policy_kwargs={"net_arch": [8]})
        .q_net.q_net[0]
        .out_features
        == 8
    )


def test_buffer_gets_the_seed_and_the_td_error_hook() -> None:
    model = IDDQN("MlpPolicy", "CartPole-v1", seed=42, **SMALL)
    assert model.replay_buffer.seed == 42
    assert model.replay_buffer._td_error_fn == model._td_errors
    model.learn(600)
    stats = model.replay_buffer.stats()
    assert stats["buffer/ts_flushes"] > 0 and stats["buffer/refreshed"] > 0
    # the ER (2000) has room for everything: IDDQN's default admits every staged transition
    assert model.replay_buffer.n_discarded == 0
    assert stats["buffer/admitted"] + model.replay_buffer.n_staged == 600


def test_replay_buffer_kwargs_override_the_mechanism_defaults_key_by_key() -> None:
    paper = {"admit_all_until_full": False, "use_value_eviction": True}
    model = IDDQN("MlpPolicy", "CartPole-v1", seed=42, replay_buffer_kwargs=paper, **SMALL)
    assert model.replay_buffer_kwargs == {**paper, "seed": 42}
    model.learn(600)
    assert model.replay_buffer.n_discarded > 0  # eq. (4) from the first flush, as the paper has it
    plain = IDDQN("MlpPolicy", "CartPole-v1", replay_buffer_class=ReplayBuffer, **SMALL)
    assert plain.replay_buffer_kwargs == {}  # SB3's buffer gets no TS options


def test_ddqn_with_the_ts_buffer_is_iddqn_without_adaptive_target() -> None:
    model = DDQN("MlpPolicy", "CartPole-v1", replay_buffer_class=TSValueReplayBuffer, seed=1, **SMALL)
    assert model.replay_buffer._td_error_fn == model._td_errors
    model.learn(500)
    assert model.replay_buffer.stats()["buffer/ts_flushes"] > 0


@pytest.mark.parametrize(
    ("kwargs", "buffer_class", "reason"),
    [
        ({"n_steps": 3}, NStepReplayBuffer, "n_steps=3"),
        (
            {"n_steps": 2, "replay_buffer_kwargs": {"ts_size": 16, "use_refresh": False}},
            NStepReplayBuffer,
            "ts_size",
        ),
    ],
)
def test_sb3_features_fall_back_to_sb3_buffers_with_a_warning(
    kwargs: dict, buffer_class: type, reason: str
) -> None:
    with pytest.warns(UserWarning, match=reason):
        model = IDDQN("MlpPolicy", "CartPole-v1", buffer_size=500, learning_starts=50, **kwargs)
    assert type(model.replay_buffer) is buffer_class
    model.learn(150)


def test_optimize_memory_usage_is_refused_at_construction_unless_a_buffer_is_chosen() -> None:
    with pytest.raises(ValueError, match="TSValueReplayBuffer does not support optimize_memory_usage=True"):
        IDDQN("MlpPolicy", "CartPole-v1", buffer_size=500, optimize_memory_usage=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = IDDQN(
            "MlpPolicy",
            "CartPole-v1",
            buffer_size=500,
            learning_starts=50,
            optimize_memory_usage=True,
            replay_buffer_class=ReplayBuffer,
            replay_buffer_kwargs={"handle_timeout_termination": False},
        )
    assert type(model.replay_buffer) is ReplayBuffer and model.replay_buffer.optimize_memory_usage
    model.learn(150)
    assert model.replay_buffer.pos > 0


def test_dict_observations_fall_back_to_the_dict_buffer() -> None:
    with pytest.warns(UserWarning, match="Dict observation"):
        model = IDDQN("MultiInputPolicy", BitFlippingEnv(n_bits=4), buffer_size=500, learning_starts=50)
    assert type(model.replay_buffer) is DictReplayBuffer
    model.learn(150)


def _pickled_fields(buffer: ReplayBuffer) -> dict[str, bytes]:
    """Each attribute of a buffer's pickled state, pickled; the gym spaces (whose lazily created RNG does
    not survive pickling byte for byte) and the staging buffer (compared on its own) left out."""
    state = buffer.__getstate__() if hasattr(buffer, "__getstate__") else vars(buffer)
    skip = {"observation_space", "action_space", "_ts"}
    return {key: pickle.dumps(value) for key, value in state.items() if key not in skip}


def test_replay_buffer_save_load_preserves_all_state_and_reattaches_the_hook(tmp_path) -> None:
    kwargs = dict(SMALL, buffer_size=500, replay_buffer_kwargs={"ts_size": 64})
    model = IDDQN("MlpPolicy", "CartPole-v1", seed=3, **kwargs).learn(1230)
    buffer = model.replay_buffer
    assert buffer.n_staged > 0  # the TS holds staged transitions, and the ER is full and has evicted
    assert buffer.full and buffer.stats()["buffer/evicted"] == buffer.n_admitted - 500 > 0
    model.save_replay_buffer(tmp_path / "buffer.pkl")

    fresh = IDDQN("MlpPolicy", "CartPole-v1", seed=4, **kwargs)
    fresh.load_replay_buffer(tmp_path / "buffer.pkl")
    loaded = fresh.replay_buffer
    assert loaded._td_error_fn == fresh._td_errors  # re-attached to the loading model
    # everything but the hook, byte for byte: ER and TS arrays, priorities, counts, sum trees, RNG state
    assert _pickled_fields(loaded) == _pickled_fields(buffer)
    assert _pickled_fields(loaded._ts) == _pickled_fields(buffer._ts)
    # the state is really there: priorities, counts and the staged TS rows
    assert loaded.stats() == buffer.stats()
    np.testing.assert_array_equal(loaded._ts.observations, buffer._ts.observations)
    fresh.learn(400)  # flushes call the re-attached hook
    assert loaded.n_flushes > buffer.n_flushes


def test_the_hook_is_not_pickled() -> None:
    model = IDDQN("MlpPolicy", "CartPole-v1", **SMALL).learn(300)
    payload = pickle.dumps(model.replay_buffer)
    assert pickle.loads(payload)._td_error_fn is None
    assert len(payload) < len(pickle.dumps(model.replay_buffer.observations)) * 20  # no model inside


#: K = 50 transitions; 400 steps admit ~280 > 200 (280 x 0.7 with value admission): the ER fills and evicts
ABLATION = {"buffer_size": 200, "learning_starts": 100, "batch_size": 32}


def is_circularly_sorted(values: np.ndarray) -> bool:
    """True if ``values`` is a rotation of a non-decreasing sequence (FIFO order of birth times)."""
    return int((np.diff(np.r_[values, values[0]]) < 0).sum()) <= 1


#: the paper's admission from the first flush and eq. (5) eviction, so that every mechanism acts
PAPER_MECHANISMS = {"admit_all_until_full": False, "use_value_eviction": True}


def ablation_run(replay_buffer_kwargs: dict | None = None, **kwargs) -> IDDQN:
    buffer_kwargs = {**PAPER_MECHANISMS, **(replay_buffer_kwargs or {})}
    model = IDDQN("MlpPolicy", "CartPole-v1", seed=0, replay_buffer_kwargs=buffer_kwargs, **ABLATION,
                  **kwargs)  # fmt: skip
    return model.learn(400)


def sampled_priority_ratio(buffer: TSValueReplayBuffer) -> float:
    """Mean priority of 4096 draws over the ER's mean priority (> 1: sampling favours high priorities)."""
    buffer.rng = np.random.default_rng(0)
    draws = buffer.sample(4096).indices
    return float(buffer._priority[draws].mean() / buffer._priority[: buffer._count].mean())


@pytest.fixture(scope="module")
def full_method() -> IDDQN:
    return ablation_run()


def test_the_full_method_runs_every_mechanism(full_method: IDDQN) -> None:
    buffer = full_method.replay_buffer
    assert buffer.full and buffer.n_evicted > 0  # eviction (eq. 5) ran
    assert buffer.n_discarded > 0 and buffer.n_refreshed > 0  # admission (eq. 4) and refresh ran
    assert not is_circularly_sorted(buffer._birth)  # eq. (5) overwrote out of FIFO order
    assert sampled_priority_ratio(buffer) > 1.05  # eq. (6) favours high priorities
    assert full_method.tau != full_method.target_update_rule.tau_base  # the adaptive rule moved tau


@pytest.mark.parametrize("switch", [*SWITCHES, "adaptive_target_update", "all"])
def test_each_ablation_switch_acts(switch: str, full_method: IDDQN) -> None:
    """Each switch changes the mechanism it names, in a run where every mechanism of the full method acts."""
    if switch == "adaptive_target_update":
        model = ablation_run(adaptive_target_update=False)
    else:
        off = SWITCHES if switch == "all" else (switch,)
        model = ablation_run(replay_buffer_kwargs={name: False for name in off})
    assert model._n_updates > 0 and np.isfinite(model.logger.name_to_value["train/loss"])
    buffer, full = model.replay_buffer, full_method.replay_buffer
    assert buffer.full and buffer.n_evicted > 0  # the ER filled: eviction (or its FIFO stand-in) ran
    if switch in ("use_ts_staging", "all"):  # straight to the ER at max priority, FIFO
        assert buffer._ts is None and buffer.n_admitted == 400 and buffer.n_discarded == 0
        assert is_circularly_sorted(buffer._birth)
    if switch == "use_value_admission":  # everything staged is admitted
        assert buffer.n_discarded == 0 and buffer.n_admitted == buffer.n_flushes * buffer.ts_size
        assert not is_circularly_sorted(buffer._birth)  # eviction still by eq. (5)
    if switch == "use_value_eviction":  # FIFO overwrite
        assert is_circularly_sorted(buffer._birth) and buffer.n_discarded > 0
    if switch in ("use_balanced_sampling", "all"):  # uniform
        assert buffer._sample_tree is None
        assert abs(sampled_priority_ratio(buffer) - 1.0) < 0.05 < sampled_priority_ratio(full) - 1.0
    if switch in ("use_refresh", "all"):
        assert buffer.n_refreshed == 0 < full.n_refreshed
    if switch == "adaptive_target_update":
        assert model.target_update_rule is None and model.tau == 0.01
    else:
        assert model.tau != 0.01


@pytest.mark.parametrize(
    ("buffer_kwargs", "name"),
    [
        ({"ts_size": 0}, "ts_size"),
        ({"admission_ratio": 1.5}, "admission_ratio"),
        ({"balance_weight": -0.1}, "balance_weight"),
        ({"admission_exponent": -1.0}, "admission_exponent"),
        ({"use_refresh": "no"}, "use_refresh"),
    ],
)
def test_bad_buffer_hyperparameters_raise_at_construction(buffer_kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        IDDQN("MlpPolicy", "CartPole-v1", buffer_size=1000, replay_buffer_kwargs=buffer_kwargs)
