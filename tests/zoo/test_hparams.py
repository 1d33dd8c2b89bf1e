"""The safe hyperparameter loader and the gymnasium ids: every shipped file loads for every id and
builds a real model, nothing is ever evaluated, unknown keys are named, types and ranges are checked."""

from __future__ import annotations

import dataclasses
import inspect

import gymnasium as gym
import pytest
import yaml
from gymnasium.utils.env_checker import check_env
from stable_baselines3 import DQN
from stable_baselines3.common.noise import NormalActionNoise
from torch import nn

from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.experiments.algorithms import zoo_algorithms
from sb3_ranch.experiments.hparams import (
    HyperparamError,
    algorithm_class,
    hparams_path,
    load_entry,
    load_hparams,
    parse_entry,
    read_file,
)
from sb3_ranch.single_robot import SingleRobotEnv
from sb3_ranch.tasks import ENV_IDS

PAPER = {"gamma": 0.9, "batch_size": 128, "learning_rate": 0.006, "tau": 0.01, "buffer_size": 100_000}


def _write(tmp_path, entry: dict, env_id: str = "RanchPatrol-v0"):
    path = tmp_path / "h.yml"
    path.write_text(yaml.safe_dump({env_id: entry}))
    return path


def _base(**extra) -> dict:
    return {"n_timesteps": 1000, "policy": "MlpPolicy", **extra}


SHARED = ("n_envs", "learning_rate", "batch_size", "gamma", "train_freq", "gradient_steps", "tau")
DQN_FAMILY = ("iddqn", "ddqn", "dqn", "per_ddqn")


@pytest.mark.parametrize("algo", list(zoo_algorithms()))
def test_every_shipped_file_loads_for_every_id_and_builds_the_model(algo):
    from sb3_ranch.envs import make_vec_env

    assert set(read_file(hparams_path(algo))) == set(ENV_IDS)
    for env_id, task in ENV_IDS.items():
        entry = load_entry(algo, env_id)
        kwargs = entry.constructor_kwargs()
        assert entry.env_kwargs["n_robots"] == 3
        env_kwargs = dict(entry.env_kwargs)
        continuous = env_kwargs.pop("continuous_actions", False)
        env = make_vec_env(task, n_envs=1, seed=0, continuous_actions=continuous, **env_kwargs)
        model = algorithm_class(algo)(env=env, seed=0, **kwargs)
        assert model.gamma == kwargs["gamma"] and model.batch_size == kwargs["batch_size"]
        if "replay_buffer_class" in kwargs:
            assert isinstance(model.replay_buffer, kwargs["replay_buffer_class"])
        env.close()


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_dqn_family_shares_the_values_tuned_on_maddqn(env_id):
    """Fair protocol: every DQN-family row uses MADDQN's tuned shared values and env kwargs."""
    reference = load_entry("ddqn", env_id)
    for algo in DQN_FAMILY:
        entry = load_entry(algo, env_id)
        assert entry.n_envs == reference.n_envs and entry.env_kwargs == reference.env_kwargs
        for key in SHARED[1:]:
            assert entry.model_kwargs[key] == reference.model_kwargs[key], (algo, key)
        assert entry.model_kwargs["policy_kwargs"] == reference.model_kwargs["policy_kwargs"]
    assert reference.env_kwargs["reward_mode"] in ("shaped", "difference")  # a shaped reward: its gamma below
    assert reference.env_kwargs["shaping_gamma"] == reference.model_kwargs["gamma"]


@pytest.mark.parametrize("algo", DQN_FAMILY)
def test_the_tuned_dqn_family_trains_with_torchs_fused_adam(algo):
    """The declared fused-Adam change (docs/benchmarks.md, "Design decisions"): every task's tuned file asks
    for fused Adam, and the built optimizer uses it."""
    from sb3_ranch.envs import make_vec_env

    for env_id in ENV_IDS:
        kwargs = load_entry(algo, env_id).constructor_kwargs()
        assert kwargs["policy_kwargs"]["optimizer_kwargs"] == {"fused": True}, env_id
    entry = load_entry(algo, "RanchPatrol-v0")  # its env: the input extractor is built for its layout
    env = make_vec_env("patrol", n_envs=1, seed=0, **entry.env_kwargs)
    model = algorithm_class(algo)(env=env, seed=0, **entry.constructor_kwargs())
    assert all(group["fused"] for group in model.policy.optimizer.param_groups)
    env.close()


def test_paper_rows_and_preset_keep_the_papers_literal_values():
    from sb3_ranch.experiments.presets import grid_specs, load_preset
    from sb3_ranch.experiments.runner import resolve_grid
    from sb3_ranch.experiments.spec import RunSpec, resolve_run

    for row in ("IDDQN-paper", "MADDQN-paper"):
        entry = resolve_run(RunSpec(row, "herding", 0, 1000, 1)).entry
        kwargs = entry.constructor_kwargs()
        for key, value in PAPER.items():
            assert kwargs[key] == value, (row, key)
        assert kwargs["policy_kwargs"]["net_arch"] == [32, 32] and kwargs["target_update_interval"] == 2
        assert entry.n_envs == 1 and entry.env_kwargs["reward_mode"] == "paper"
        assert entry.env_kwargs["decision_interval"] == 1 and not entry.env_kwargs["obs_agent_id"]
    specs = [s for s in grid_specs(load_preset("paper")) if s.algorithm != "Heuristic"]
    for spec, run in zip(specs, resolve_grid(specs), strict=True):
        inputs = run.inputs()
        hyper = inputs["hyperparameters"]
        assert {k: hyper[k] for k in PAPER} == PAPER, spec.run_id
        assert inputs["env_kwargs"]["reward_mode"] == "paper" and hyper["n_envs"] == 1
        if spec.algorithm not in ("MATD3", "ISTD3"):
            assert hyper["target_update_interval"] == 2


def test_td3_keeps_the_papers_noise_settings():
    td3 = load_hparams("td3", "RanchHerding-v0")
    assert td3["policy_delay"] == 2
    assert isinstance(td3["action_noise"], NormalActionNoise)
    assert td3["target_policy_noise"] == pytest.approx(0.01**0.5)


def test_yaml_tags_are_never_constructed(tmp_path):
    marker = tmp_path / "pwned"
    path = tmp_path / "evil.yml"
    path.write_text(f'RanchPatrol-v0: !!python/object/apply:os.system ["touch {marker}"]\n')
    with pytest.raises(yaml.constructor.ConstructorError):
        load_entry("dqn", "RanchPatrol-v0", path)
    assert not marker.exists()


@pytest.mark.parametrize(
    "entry, message",
    [
        (_base(policy_kwargs="dict(net_arch=[64, 64])"), "policy_kwargs must be a mapping"),
        (_base(replay_buffer_class="__import__('os').system('touch {marker}')"), "replay_buffer_class"),
        (_base(replay_buffer_class="stable_baselines3.HerReplayBuffer"), "replay_buffer_class"),
        (_base(policy_kwargs={"activation_fn": "nn.ReLU"}), "activation_fn"),
        (_base(policy="stable_baselines3.dqn.policies.DQNPolicy"), "policy must be one of"),
    ],
)
def test_strings_are_never_evaluated_or_imported(tmp_path, entry, message):
    marker = tmp_path / "pwned"
    entry = {k: v.format(marker=marker) if isinstance(v, str) else v for k, v in entry.items()}
    with pytest.raises(HyperparamError, match=message):
        load_entry("dqn", "RanchPatrol-v0", _write(tmp_path, entry))
    assert not marker.exists()


def test_unknown_keys_are_rejected_and_all_named(tmp_path):
    with pytest.raises(HyperparamError) as error:
        entry = _base(lerning_rate=0.1, foo=1, learning_rate=0.1)
        load_entry("dqn", "RanchPatrol-v0", _write(tmp_path, entry))
    assert "foo" in str(error.value) and "lerning_rate" in str(error.value)
    assert "learning_rate" in str(error.value).split("allowed:")[1]


@pytest.mark.parametrize(
    "entry, name",
    [
        (_base(policy_kwargs={"net_arc": [32]}), "net_arc"),
        (_base(env_kwargs={"n_robot": 3}), "n_robot"),
        (_base(replay_buffer_class="PrioritizedReplayBuffer", replay_buffer_kwargs={"alpah": 0.5}), "alpah"),
        (_base(replay_buffer_kwargs={"alpha": 0.5}), "alpha"),  # SB3's ReplayBuffer has no alpha
    ],
)
def test_unknown_nested_keys_are_named(tmp_path, entry, name):
    with pytest.raises(HyperparamError, match=f"unknown key.*{name}"):
        load_entry("ddqn", "RanchPatrol-v0", _write(tmp_path, entry))


@pytest.mark.parametrize(
    "entry, message",
    [
        (_base(buffer_size="1e5"), "buffer_size must be int.*write 100000"),
        (_base(batch_size=12.5), "batch_size must be int"),
        (_base(batch_size=True), "batch_size must be int"),
        (_base(gamma=1.5), r"gamma must be float in \[0, 1\]"),
        (_base(tau=0.0), r"tau must be float in \(0, 1\]"),
        (_base(learning_rate=-1), "learning_rate"),
        (_base(learning_rate=float("nan")), "learning_rate must be float.*got nan"),
        (_base(exploration_fraction="a lot"), "exploration_fraction must be float"),
        (_base(train_freq=[4, "stepz"]), r"train_freq\[1\]"),
        (_base(train_freq=0), "train_freq"),
        (_base(policy_kwargs={"net_arch": [32, -1]}), "net_arch"),
        (_base(env_kwargs={"n_robots": 11}), r"env_kwargs: n_robots must be an integer in \[1, 10\], got 11"),
        (_base(env_kwargs={"continuous_actions": True}), "continuous_actions must be false"),
        (_base(seed=3), "seed: pass the seed on the command line"),
        (_base(action_noise=0.1), "use noise_type and noise_std"),
        (_base(noise_type="normal"), "only the TD3 files"),
        ({"policy": "MlpPolicy"}, "must set n_timesteps"),
    ],
)
def test_types_ranges_and_reserved_keys(tmp_path, entry, message):
    with pytest.raises(HyperparamError, match=message):
        load_entry("dqn", "RanchPatrol-v0", _write(tmp_path, entry))


def test_td3_needs_continuous_actions_and_noise_names_are_checked():
    with pytest.raises(HyperparamError, match="continuous_actions must be true"):
        load_entry("td3", "RanchPatrol-v0", overrides={"env_kwargs": {"continuous_actions": False}})
    with pytest.raises(HyperparamError, match="noise_type must be one of"):
        load_entry("td3", "RanchPatrol-v0", overrides={"noise_type": "pink"})


def test_conversions_to_constructor_objects():
    entry = parse_entry(
        "ddqn",
        "RanchHerding-v0",
        _base(
            train_freq=[4, "episode"],
            policy_kwargs={"net_arch": [64, 64], "activation_fn": "tanh", "optimizer_class": "adamw"},
            replay_buffer_class="PrioritizedReplayBuffer",
            replay_buffer_kwargs={"alpha": 0.7},
        ),
    )
    from torch.optim import AdamW

    from sb3_ranch.buffers import PrioritizedReplayBuffer

    kwargs = entry.constructor_kwargs()
    assert kwargs["train_freq"] == (4, "episode")
    policy_kwargs = {"net_arch": [64, 64], "activation_fn": nn.Tanh, "optimizer_class": AdamW}
    assert kwargs["policy_kwargs"] == policy_kwargs
    assert kwargs["replay_buffer_class"] is PrioritizedReplayBuffer
    assert kwargs["replay_buffer_kwargs"] == {"alpha": 0.7}
    assert entry.n_envs == 1 and entry.n_timesteps == 1000


def test_overrides_merge_nested_mappings_key_by_key():
    overrides = {"env_kwargs": {"n_robots": 2}, "learning_rate": 1e-3}
    entry = load_entry("td3", "RanchHerding-v0", overrides=overrides)
    shipped = load_entry("td3", "RanchHerding-v0").env_kwargs
    assert entry.env_kwargs == {**shipped, "n_robots": 2} and entry.env_kwargs["continuous_actions"]
    assert entry.model_kwargs["learning_rate"] == 1e-3
    first, second = entry.constructor_kwargs(n_actions=2), entry.constructor_kwargs(n_actions=2)
    assert first["action_noise"] is not second["action_noise"]  # no noise state shared between models


def test_bad_algo_and_missing_id_are_clear_errors():
    with pytest.raises(HyperparamError, match="algo must be one of"):
        load_hparams("a2c", "RanchHerding-v0")
    with pytest.raises(HyperparamError, match="CartPole-v1.*not in"):
        load_hparams("dqn", "CartPole-v1")


def test_gymnasium_ids_make_a_checked_single_robot_env():
    for env_id, task in ENV_IDS.items():
        assert env_id in gym.registry
        env = gym.make(env_id)
        assert isinstance(env.unwrapped, SingleRobotEnv)
        check_env(env.unwrapped, skip_render_check=True)
        obs, _ = env.reset(seed=1)
        obs2, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs2) and isinstance(reward, float), task
        env.close()
    with pytest.raises(ValueError, match="n_robots must be 1"):
        gym.make("RanchHerding-v0", n_robots=3)
    env = gym.make("sb3_ranch.registration:RanchInterception-v0", n_cattle=5, max_cycles=10)
    env.reset(seed=0)
    ends = [env.step(env.action_space.sample())[2:4] for _ in range(10)]
    assert ends[-1] == (False, True) and not any(map(any, ends[:-1]))  # the env's own max_cycles truncation
    env.close()


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"replay_buffer_kwargs": {"admission_ratio": 1.5}}, "admission_ratio"),
        ({"replay_buffer_kwargs": {"use_ts_stageing": False}}, "unknown key.*use_ts_stageing"),
        ({"replay_buffer_kwargs": {"use_refresh": "no"}}, "use_refresh must be bool"),
        ({"target_update_kwargs": {"tau_mni": 0.1}}, "unknown key.*tau_mni"),
        ({"env_complexity": 2.0}, "env_complexity"),
    ],
)
def test_iddqn_buffer_and_target_update_options_are_checked_at_load_time(overrides, message):
    with pytest.raises(HyperparamError, match=message):
        load_entry("iddqn", "RanchHerding-v0", overrides=overrides)


def test_iddqn_ablation_override_switches_one_mechanism_off_and_keeps_the_rest():
    kwargs = load_hparams(
        "iddqn", "RanchHerding-v0", overrides={"replay_buffer_kwargs": {"use_refresh": False}}
    )
    assert kwargs["replay_buffer_kwargs"]["use_refresh"] is False
    assert kwargs["replay_buffer_kwargs"]["admission_ratio"] == 0.7
    assert kwargs["replay_buffer_kwargs"]["use_ts_staging"] is True


def test_shaped_rewards_take_the_learners_gamma():
    def env_kwargs(gamma, **env):
        return parse_entry("ddqn", "RanchPatrol-v0", _base(gamma=gamma, env_kwargs=env)).env_kwargs

    assert env_kwargs(0.95, reward_mode="shaped")["shaping_gamma"] == 0.95  # filled in
    assert env_kwargs(0.95, reward_mode="shaped", shaping_gamma=0.95)["shaping_gamma"] == 0.95
    assert env_kwargs(0.95, reward_mode="shaped", shaping_gamma=1.0)["shaping_gamma"] == 1.0
    with pytest.raises(HyperparamError, match=r"shaping_gamma \(0.99\) must equal gamma \(0.95\) or 1.0"):
        env_kwargs(0.95, reward_mode="shaped", shaping_gamma=0.99)
    assert "shaping_gamma" not in env_kwargs(0.95, reward_mode="paper")
    # the difference-reward potential is shaping too: same rule
    level = {"role_hints": "none"}
    assert env_kwargs(0.95, reward_mode="difference", **level)["shaping_gamma"] == 0.95
    with pytest.raises(HyperparamError, match=r"shaping_gamma \(0.5\) must equal gamma"):
        env_kwargs(0.95, reward_mode="difference", shaping_gamma=0.5, **level)


def test_a_null_features_extractor_undoes_the_files_choice():
    """A preset layer with ``features_extractor: null`` runs SB3's flat input, at any level."""
    from sb3_ranch.experiments.hparams import load_entry

    entry = load_entry("ddqn", "RanchPatrol-v0", overrides={"policy_kwargs": {"features_extractor": None}})
    assert "features_extractor_class" not in entry.constructor_kwargs()["policy_kwargs"]
    assert entry.constructor_kwargs()["policy_kwargs"]["net_arch"] == [64, 64]
    polar = load_entry("ddqn", "RanchPatrol-v0").constructor_kwargs()["policy_kwargs"]
    assert "features_extractor_class" in polar  # the shipped file's choice, for contrast


#: the paper rows' mechanism options, written out by hand: a changed class or file default must not move them
IDDQN_PAPER_MECHANISMS = {
    "replay_buffer_kwargs": {
        "handle_timeout_termination": True, "ts_size": None, "admission_ratio": 0.7, "admission_mode": "eq4",
        "admission_min_probability": 0.1, "admission_exponent": 0.6, "admission_offset": 0.01,
        "count_offset": 2.718281828459045, "eviction_scale": 1.0, "eviction_exponent": 1.0,
        "eviction_offset": 0.001, "eviction_fifo_fraction": 0.25, "balance_weight": 0.5,
        "balance_epsilon": 0.01, "count_diversified_sampling": False, "refresh_size": None,
        "importance_sampling": False, "beta0": 0.4, "use_ts_staging": True, "use_value_admission": True,
        "use_value_eviction": True, "use_balanced_sampling": True, "use_refresh": True,
        "admit_all_until_full": False, "eviction_age_weight": 0.0,
    },
    "adaptive_target_update": True,
    "target_update_kwargs": {
        "tau_min": None, "tau_max": None, "complexity_weight": 0.5, "failure_weight": 0.5,
        "td_fast_rate": 0.1, "td_slow_rate": 0.01, "trend_scale": 0.25,
    },
    "env_complexity": None,
}  # fmt: skip


@pytest.mark.parametrize("task", ["patrol", "interception", "herding"])
def test_iddqn_paper_pins_every_mechanism_option(task):
    """Every option of the TS buffer and of the adaptive target update is in the row's own overrides
    (so no class or file default reaches it), at the values written above."""
    from sb3_ranch.algos.target_update import AdaptiveTargetUpdateConfig
    from sb3_ranch.buffers import TSValueReplayBuffer
    from sb3_ranch.buffers.config import TSValueConfig
    from sb3_ranch.experiments.algorithms import get_algorithm
    from sb3_ranch.experiments.spec import RunSpec, resolve_run

    pins = get_algorithm("IDDQN-paper").overrides
    buffer_options = {"handle_timeout_termination", *TSValueConfig.__dataclass_fields__}
    assert set(pins["replay_buffer_kwargs"]) == buffer_options
    assert set(pins["target_update_kwargs"]) == set(AdaptiveTargetUpdateConfig.__dataclass_fields__)
    ctor = set(inspect.signature(IDDQN.__init__).parameters) - set(inspect.signature(DQN.__init__).parameters)
    assert ctor <= set(pins), "an IDDQN option the paper row does not pin"
    kwargs = resolve_run(RunSpec("IDDQN-paper", task, 0, 1000, 1)).entry.model_kwargs
    assert kwargs["replay_buffer_class"] is TSValueReplayBuffer
    assert {key: kwargs[key] for key in IDDQN_PAPER_MECHANISMS} == IDDQN_PAPER_MECHANISMS


def test_iddqn_paper_builds_the_pinned_buffer_and_target_rule():
    from sb3_ranch.experiments.spec import RunSpec, resolve_run
    from sb3_ranch.experiments.training import build_model

    run = resolve_run(RunSpec("IDDQN-paper", "patrol", 0, 100, 1, hyperparameters={"buffer_size": 2000}))
    model = build_model(run)
    pinned = dict(IDDQN_PAPER_MECHANISMS["replay_buffer_kwargs"])
    del pinned["handle_timeout_termination"]
    assert dataclasses.asdict(model.replay_buffer.config) == pinned
    assert model.replay_buffer.handle_timeout_termination is True
    config = dataclasses.asdict(model.target_update_rule.config)
    assert config == IDDQN_PAPER_MECHANISMS["target_update_kwargs"]


def test_maddqn_paper_pins_uniform_replay():
    from stable_baselines3.common.buffers import ReplayBuffer

    from sb3_ranch.experiments.algorithms import get_algorithm
    from sb3_ranch.experiments.spec import RunSpec, resolve_run

    pins = get_algorithm("MADDQN-paper").overrides
    reserved = {"self", "buffer_size", "observation_space", "action_space", "device", "n_envs"}
    options = set(inspect.signature(ReplayBuffer.__init__).parameters) - reserved - {"optimize_memory_usage"}
    assert set(pins["replay_buffer_kwargs"]) == options
    kwargs = resolve_run(RunSpec("MADDQN-paper", "herding", 0, 1000, 1)).entry.model_kwargs
    assert kwargs["replay_buffer_class"] is ReplayBuffer
    assert kwargs["replay_buffer_kwargs"] == {"handle_timeout_termination": True}


def test_the_paper_preset_reads_the_papers_settings_from_one_place():
    from sb3_ranch.experiments import paper
    from sb3_ranch.experiments.presets import load_preset

    preset = load_preset("paper")
    assert preset.paper_settings and not preset.hyperparameters  # nothing copied into the YAML
    assert dict(preset.env_kwargs) == {**paper.PAPER_ENV_KWARGS, "max_cycles": 500}
    shared = dict(paper.PAPER_HYPERPARAMETERS)
    assert preset.overrides_for("MATD3") == {**shared, **paper.PAPER_TD3_HYPERPARAMETERS}
    assert preset.overrides_for("ISTD3") == {**shared, **paper.PAPER_TD3_HYPERPARAMETERS}
    assert preset.overrides_for("maddqn") == {**shared, **paper.PAPER_DQN_HYPERPARAMETERS}
    assert preset.overrides_for("Heuristic") == shared
