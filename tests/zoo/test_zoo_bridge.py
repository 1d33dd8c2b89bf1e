"""The RL Zoo bridge with the real rl_zoo3 2.9 on the real ranch envs: training with our YAML on every
task, callback frequencies counted in SB3 timesteps, optuna on sqlite, loading a trial, enjoy, safety
of the command line overrides."""

from __future__ import annotations

import threading

import numpy as np
import optuna
import pytest
import yaml

from sb3_ranch.algos.entity_features import EntityPolarExtractor
from sb3_ranch.experiments.hparams import algorithm_class, load_entry
from sb3_ranch.zoo.bridge import make_ranch_vec_env
from sb3_ranch.zoo.cli import main
from sb3_ranch.zoo.enjoy import enjoy_ranch
from sb3_ranch.zoo.samplers import NET_ARCHS, SEARCH_SPACES

# short episodes keep the evaluation episodes cheap; everything else comes from zoo_hparams/*.yml
SHORT = ["--env-kwargs", "max_cycles:40"]


def _train(folder, algo: str, env_id: str, *extra: str) -> None:
    argv = ["train", "--algo", algo, "--env", env_id, "-f", str(folder), "--seed", "0", "--verbose", "0"]
    assert main([*argv, *SHORT, *extra]) == 0


def _run_dir(folder, algo: str, env_id: str):
    return folder / algo / f"{env_id}_1"


@pytest.mark.slow
@pytest.mark.parametrize(
    "algo, env_id, n_timesteps, buffer",
    [("iddqn", "RanchPatrol-v0", 3000, "TSValueReplayBuffer"),
     ("iddqn", "RanchInterception-v0", 3000, "TSValueReplayBuffer"),
     ("iddqn", "RanchHerding-v0", 3000, "TSValueReplayBuffer"),
     ("per_ddqn", "RanchPatrol-v0", 1440, "PrioritizedReplayBuffer"),
     ("td3", "RanchHerding-v0", 1440, "ReplayBuffer")],
)  # fmt: skip
def test_zoo_train_with_our_yaml_on_each_task(tmp_path, algo, env_id, n_timesteps, buffer):
    # dqn.yml goes through rl_zoo3 in tests/zoo/test_zoo_logging.py, ddqn.yml in the tests below
    half = n_timesteps // 2
    _train(tmp_path, algo, env_id, "-n", str(n_timesteps), "--eval-freq", str(half), "--eval-episodes", "3")
    run = _run_dir(tmp_path, algo, env_id)
    model = algorithm_class(algo).load(run / f"{env_id}.zip")
    assert model.num_timesteps >= n_timesteps
    entry = load_entry(algo, env_id)  # the shipped file's values reach the model
    kwargs = entry.constructor_kwargs()
    assert model.gamma == kwargs["gamma"] and model.batch_size == kwargs["batch_size"]
    assert model.lr_schedule(1.0) == kwargs["learning_rate"]
    assert model.n_envs == 3 * entry.n_envs  # n_envs games, three robots each sharing the policy
    assert type(model.replay_buffer).__name__ == buffer
    saved = yaml.safe_load((run / env_id / "config.yml").read_text())  # plain data, safe to read
    assert saved["env_kwargs"] == {**entry.env_kwargs, "max_cycles": 40}
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [half, n_timesteps]


@pytest.mark.slow
def test_eval_and_checkpoint_frequencies_are_counted_in_timesteps(tmp_path):
    # 2 games x 3 robots: one vec-env step = 6 SB3 timesteps. rl_zoo3 alone would divide by n_envs=2
    # only and evaluate every 300 calls = 1800 timesteps, save every 450 calls = 2700 timesteps.
    extra = ["-n", "1800", "-params", "n_envs:2", "--eval-freq", "600", "--save-freq", "900"]
    _train(tmp_path, "ddqn", "RanchPatrol-v0", *extra, "--eval-episodes", "2")
    run = _run_dir(tmp_path, "ddqn", "RanchPatrol-v0")
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [600, 1200, 1800]
    assert sorted(p.name for p in run.glob("rl_model_*_steps.zip")) == [
        "rl_model_1800_steps.zip",
        "rl_model_900_steps.zip",
    ]


@pytest.mark.slow
def test_optimize_two_trials_on_sqlite_then_train_from_a_trial(tmp_path):
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    argv = ["optimize", "--algo", "iddqn", "--env", "RanchHerding-v0", "-n", "1200", "--n-trials", "2"]
    argv += ["--n-evaluations", "2", "--eval-episodes", "2", "--storage", storage, "--study-name", "herd"]
    argv += ["--sampler", "random", "--optimization-log-path", str(tmp_path / "trials")]
    assert main([*argv, "-f", str(tmp_path / "logs"), "--seed", "0", "--verbose", "0", *SHORT]) == 0
    study = optuna.load_study(study_name="herd", storage=storage)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 2
    for trial in study.trials:
        assert {"admission_ratio", "balance_weight", "ts_size", "net_arch"} <= set(trial.params)
        # n_evaluations=2 over 1200 timesteps: trial evaluations every 600 timesteps, not every 1800
        timesteps = np.load(tmp_path / "trials" / f"trial_{trial.number}" / "evaluations.npz")["timesteps"]
        assert timesteps.tolist() == [600, 1200]
        trial_model = algorithm_class("iddqn").load(
            tmp_path / "trials" / f"trial_{trial.number}" / "best_model.zip"
        )
        assert isinstance(
            trial_model.q_net.features_extractor, EntityPolarExtractor
        )  # the file's encoding kept
    params = study.trials[0].params  # trial 0: rl_zoo3 alone would silently ignore it
    _train(tmp_path / "best", "iddqn", "RanchHerding-v0", "-n", "300", "--eval-freq", "-1",
           "--storage", storage, "--study-name", "herd", "--trial-id", "0")  # fmt: skip
    model = algorithm_class("iddqn").load(
        _run_dir(tmp_path / "best", "iddqn", "RanchHerding-v0") / "RanchHerding-v0.zip"
    )
    assert model.gamma == pytest.approx(1 - params["one_minus_gamma"])
    assert model.batch_size == 2 ** params["batch_size_pow"]
    assert model.replay_buffer.config.admission_ratio == pytest.approx(params["admission_ratio"])
    assert model.policy_kwargs["net_arch"] == NET_ARCHS[params["net_arch"]]
    # herding's file reads the entity slots' range and bearing: the trial keeps that encoding
    assert model.policy_kwargs["features_extractor_class"] is EntityPolarExtractor
    assert isinstance(model.q_net.features_extractor, EntityPolarExtractor)


@pytest.mark.slow
@pytest.mark.parametrize("n_jobs", [1, 2])
def test_trials_share_one_sampler_wrapper_and_the_table_is_restored(tmp_path, monkeypatch, n_jobs):
    """Trials in optuna's threads (``--n-jobs 2``) all sample through one wrapper of the registered space,
    keep the file's encoding, and leave rl_zoo3's table as it was: per-trial swaps of the shared table
    would give each trial its own wrapper and, run concurrently, restore each other's entries."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER

    space, converter = SEARCH_SPACES["iddqn"]
    both_sampling = threading.Barrier(n_jobs, timeout=120)  # n_jobs 2: both trials inside sampling at once
    seen = []

    def sampler(trial, *args):
        both_sampling.wait()
        seen.append(HYPERPARAMS_SAMPLER["iddqn"])  # the entry a trial samples through
        return space(trial, *args)

    monkeypatch.setitem(SEARCH_SPACES, "iddqn", (sampler, converter))
    argv = ["optimize", "--algo", "iddqn", "--env", "RanchHerding-v0", "-n", "600", "--n-trials", "2"]
    argv += ["--n-jobs", str(n_jobs), "--n-evaluations", "1", "--eval-episodes", "1", "--sampler", "random"]
    argv += ["--optimization-log-path", str(tmp_path / "trials"), "-f", str(tmp_path / "logs")]
    assert main([*argv, "--seed", "0", "--verbose", "0", *SHORT]) == 0
    assert len(seen) == 2 and seen[0] is seen[1] and seen[0] is not sampler
    assert HYPERPARAMS_SAMPLER["iddqn"] is sampler  # restored after the study
    for trial in (0, 1):
        model = algorithm_class("iddqn").load(tmp_path / "trials" / f"trial_{trial}" / "best_model.zip")
        assert isinstance(model.q_net.features_extractor, EntityPolarExtractor)


@pytest.mark.slow
def test_params_overrides_are_parsed_safely_and_validated(tmp_path, capsys):
    def status(env_id: str, *params: str) -> int:
        argv = ["train", "--algo", "ddqn", "--env", env_id, "-f", str(tmp_path), "-n", "200"]
        return main([*argv, "-params", *params])

    marker = tmp_path / "pwned"
    assert status("RanchPatrol-v0", f"gamma:__import__('os').system('touch {marker}')") == 2
    assert not marker.exists()
    assert "error: gamma must be float" in capsys.readouterr().err
    assert status("RanchPatrol-v0", "lerning_rate:0.1") == 2
    assert "unknown key(s) in ddqn.yml[RanchPatrol-v0]: lerning_rate" in capsys.readouterr().err
    assert status("RanchPatrl-v0", "gamma:0.5") == 2
    assert "'RanchPatrl-v0' is not a registered gymnasium id" in capsys.readouterr().err
    _train(tmp_path, "ddqn", "RanchPatrol-v0", "-n", "300", "--eval-freq", "-1",
           "-params", "learning_rate:1e-3", "policy_kwargs:{net_arch: [16, 16]}")  # fmt: skip
    model = algorithm_class("ddqn").load(_run_dir(tmp_path, "ddqn", "RanchPatrol-v0") / "RanchPatrol-v0.zip")
    assert model.lr_schedule(1.0) == 0.001 and model.policy_kwargs["net_arch"] == [16, 16]
    # --deterministic and --num-threads: the options rl_zoo3's enjoy --help lists are accepted too
    enjoy = ["--algo", "ddqn", "--env", "RanchPatrol-v0", "-f", str(tmp_path), "-n", "100"]
    stats = enjoy_ranch([*enjoy, "--deterministic", "--num-threads", "1"])
    assert stats["episodes"] >= 6  # 100 steps of 40-step episodes, 3 robots each
    # enjoy plays whole episodes with run_episode; its statistics are SB3's VecMonitor's on the vector env
    run = _run_dir(tmp_path, "ddqn", "RanchPatrol-v0")
    env_kwargs = yaml.safe_load((run / "RanchPatrol-v0" / "config.yml").read_text())["env_kwargs"]
    one_game = _vec_monitor_stats(model, env_kwargs, n_envs=1, seed=0, steps=100)  # enjoy's defaults
    assert stats["episodes"] == one_game["episodes"] and stats["success_rate"] == one_game["success_rate"]
    assert stats["mean_reward"] == pytest.approx(one_game["mean_reward"], rel=1e-6)
    two_games = enjoy_ranch([*enjoy, "--n-envs", "2", "--seed", "3"])
    reference = _vec_monitor_stats(model, env_kwargs, n_envs=2, seed=3, steps=100)
    assert two_games["episodes"] == reference["episodes"] > stats["episodes"]
    assert two_games["success_rate"] == reference["success_rate"]
    # VecMonitor sums each robot's return in float32, run_episode the team's in float64
    assert two_games["mean_reward"] == pytest.approx(reference["mean_reward"], rel=1e-6)


def _vec_monitor_stats(model, env_kwargs: dict, n_envs: int, seed: int, steps: int) -> dict[str, float]:
    """Robot-episode statistics of ``steps`` greedy steps on the zoo's vector env, as SB3's VecMonitor
    records them (the loop ``zoo enjoy`` ran before it used the shared episode loop)."""
    env = make_ranch_vec_env("patrol", n_envs, seed, env_kwargs)
    rewards, successes = [], []
    obs = env.reset()
    for _ in range(steps):
        obs, _, dones, infos = env.step(model.predict(obs, deterministic=True)[0])
        for info in (infos[i] for i in np.flatnonzero(dones)):
            rewards.append(float(info["episode"]["r"]))
            successes.append(float(info["is_success"]))
    env.close()
    return {"episodes": len(rewards), "mean_reward": np.mean(rewards), "success_rate": np.mean(successes)}


def test_unknown_command_is_an_error_and_help_lists_ids(capsys):
    assert main(["fly"]) == 2
    assert main([]) == 2
    assert main(["--help"]) == 0
    assert "RanchHerding-v0" in capsys.readouterr().out
