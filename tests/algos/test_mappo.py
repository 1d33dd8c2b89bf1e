"""MAPPO and IPPO: the robot-and-state vector env against the joint env, a value function that reads the
global state and an actor that does not, decentralised execution, save/load, and both rows on the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces
from mpe2 import simple_spread_v4
from stable_baselines3 import PPO

from sb3_ranch import MAPPO
from sb3_ranch.algos.mappo import MAPPOPolicy, RobotStateVecEnv, make_robot_state_vec_env
from sb3_ranch.envs.joint import make_joint_vec_env
from sb3_ranch.envs.vector import SharedPolicyVecEnv
from sb3_ranch.experiments.cli import main
from sb3_ranch.experiments.hparams import HPARAMS_DIR
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import make_train_env

N_AGENTS, OBS_DIM, STATE_DIM = 3, 18, 54  # simple_spread_v4: its state() is the agents' observations


def spread_env(n_envs: int = 2, seed: int = 0) -> RobotStateVecEnv:
    return make_robot_state_vec_env(simple_spread_v4.parallel_env, n_envs=n_envs, seed=seed, max_cycles=5)


def test_every_robot_sees_its_observation_and_its_copys_state() -> None:
    env = spread_env(n_envs=2, seed=3)
    joint = make_joint_vec_env(simple_spread_v4.parallel_env, n_envs=2, seed=3, max_cycles=5)
    agents_space = joint.observation_space["agents"]
    robot_space = spaces.Box(agents_space.low[0], agents_space.high[0], dtype=np.float32)
    assert env.observation_space == spaces.Dict(
        {"obs": robot_space, "state": joint.observation_space["state"]}
    )
    assert robot_space.shape == (OBS_DIM,) and env.action_space == spaces.Discrete(5)
    assert env.num_envs == 6
    obs, joint_obs = env.reset(), joint.reset()
    rng = np.random.default_rng(0)
    for _ in range(5):  # the last step ends every copy's episode (max_cycles 5)
        np.testing.assert_array_equal(obs["obs"], joint_obs["agents"].reshape(6, OBS_DIM))
        np.testing.assert_array_equal(obs["state"], np.repeat(joint_obs["state"], 3, axis=0))
        actions = rng.integers(5, size=6)
        obs, rewards, dones, infos = env.step(actions)
        joint_obs, joint_rewards, joint_dones, joint_infos = joint.step(actions.reshape(2, 3))
        np.testing.assert_array_equal(rewards, np.repeat(joint_rewards, 3))  # the team reward, per robot
        np.testing.assert_array_equal(dones, np.repeat(joint_dones, 3))
    assert dones.all()
    for index, info in enumerate(infos):
        copy, robot = divmod(index, 3)
        terminal = joint_infos[copy]["terminal_observation"]
        np.testing.assert_array_equal(info["terminal_observation"]["obs"], terminal["agents"][robot])
        np.testing.assert_array_equal(info["terminal_observation"]["state"], terminal["state"])
        assert info["episode"]["r"] == pytest.approx(joint_infos[copy]["team_return"])
    assert env.seed(7) == [7, 7, 7, 8, 8, 8]


def _probe(model: MAPPO, obs: np.ndarray, state: np.ndarray) -> tuple[th.Tensor, th.Tensor]:
    """The action probabilities and the values of ``{"obs": obs, "state": state}``."""
    tensors, _ = model.policy.obs_to_tensor({"obs": obs, "state": state})
    with th.no_grad():
        return model.policy.get_distribution(tensors).distribution.probs, model.policy.predict_values(tensors)


def test_the_value_function_reads_the_state_and_the_actor_does_not() -> None:
    model = MAPPO("MultiInputPolicy", spread_env(), n_steps=8, batch_size=16, seed=0)
    assert isinstance(model.policy, MAPPOPolicy)
    assert model.policy.mlp_extractor.policy_net[0].in_features == OBS_DIM
    assert model.policy.mlp_extractor.value_net[0].in_features == OBS_DIM + STATE_DIM
    assert model.policy.pi_features_extractor.keys == ("obs",)
    assert model.policy.vf_features_extractor.keys == ("obs", "state")
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(4, OBS_DIM)).astype(np.float32)
    state = rng.normal(size=(4, STATE_DIM)).astype(np.float32)
    probs, values = _probe(model, obs, state)
    other_probs, other_values = _probe(model, obs, state + rng.normal(size=state.shape).astype(np.float32))
    assert th.equal(probs, other_probs)  # the actor never reads the state
    assert th.all(values != other_values)  # the value function does
    moved_probs, moved_values = _probe(model, obs + 1.0, state)
    assert not th.allclose(probs, moved_probs) and th.all(moved_values != values)
    # execution from the robots' observations alone, the same actions whatever the state
    actions, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(actions, probs.argmax(dim=1).numpy())
    np.testing.assert_array_equal(
        model.predict({"obs": obs, "state": -state}, deterministic=True)[0], actions
    )


def test_a_trained_actor_still_ignores_the_state() -> None:
    model = MAPPO("MultiInputPolicy", spread_env(), n_steps=8, batch_size=16, n_epochs=2, seed=0)
    model.learn(96)  # two rollouts of 8 steps x 6 robots: the actor's gradients never touch the state
    obs = np.random.default_rng(2).normal(size=(3, OBS_DIM)).astype(np.float32)
    states = np.random.default_rng(3).normal(size=(2, 3, STATE_DIM)).astype(np.float32)
    assert th.equal(_probe(model, obs, states[0])[0], _probe(model, obs, states[1])[0])


def test_save_load_round_trip(tmp_path: Path) -> None:
    model = MAPPO("MultiInputPolicy", spread_env(), n_steps=8, batch_size=16, n_epochs=2, seed=1)
    model.learn(48)
    model.save(tmp_path / "mappo.zip")
    loaded = MAPPO.load(tmp_path / "mappo.zip", env=spread_env())
    for (name, value), (_, loaded_value) in zip(
        model.policy.state_dict().items(), loaded.policy.state_dict().items(), strict=True
    ):
        assert th.allclose(value, loaded_value), name
    assert loaded.policy.vf_features_extractor.keys == ("obs", "state")
    obs = np.random.default_rng(4).normal(size=(3, OBS_DIM)).astype(np.float32)
    np.testing.assert_array_equal(
        model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0]
    )
    loaded.learn(48, reset_num_timesteps=False)
    assert loaded.num_timesteps == 96


def test_only_envs_with_the_state_are_accepted() -> None:
    with pytest.raises(ValueError, match="observation_space"):
        MAPPO("MultiInputPolicy", make_joint_vec_env(simple_spread_v4.parallel_env, n_envs=1, max_cycles=5))
    with pytest.raises(ValueError, match="joint_env"):
        RobotStateVecEnv(make_joint_vec_env(simple_spread_v4.parallel_env, n_envs=1, max_cycles=5))


def test_the_rows_train_on_their_envs() -> None:
    ippo, mappo = (resolve_run(RunSpec(row, "herding", 0, 100, 1)) for row in ("IPPO", "MAPPO"))
    assert ippo.model_class is PPO and mappo.model_class is MAPPO
    ippo_env, mappo_env = make_train_env(ippo), make_train_env(mappo)
    assert isinstance(ippo_env.unwrapped, SharedPolicyVecEnv) and ippo_env.action_space == spaces.Discrete(9)
    assert isinstance(mappo_env.unwrapped, RobotStateVecEnv) and mappo_env.num_envs == ippo_env.num_envs
    assert mappo_env.observation_space["obs"] == ippo_env.observation_space
    ippo_env.close()
    mappo_env.close()


@pytest.mark.parametrize(("row", "file", "algo"), [("IPPO", "ppo", PPO), ("MAPPO", "mappo", MAPPO)])
def test_cli_trains_saves_and_evaluates_the_row(row: str, file: str, algo: type, tmp_path: Path) -> None:
    """The shipped file's herding entry with short rollouts (8 steps of 4 copies x 3 robots)."""
    entry = yaml.safe_load((HPARAMS_DIR / f"{file}.yml").read_text())["RanchHerding-v0"]
    hparams = tmp_path / f"{file}.yml"
    hparams.write_text(
        yaml.safe_dump({"RanchHerding-v0": {**entry, "n_steps": 8, "batch_size": 48, "n_epochs": 2}})
    )
    argv = ["train", "--algo", row, "--task", "herding", "--seed", "0", "--timesteps", "200"]
    argv += ["--hparams", str(hparams), "--eval-episodes", "1", "--out", str(tmp_path), "--no-progress-bar"]
    assert main([*argv, "--env-kwarg", "max_cycles=20"]) == 0
    run = tmp_path / "runs" / "herding" / row / "seed_0"
    assert (run / "result.json").is_file()
    model = algo.load(run / "model.zip")
    assert type(model) is algo and model.num_timesteps == 288  # whole rollouts of 8 x 12 robot steps
