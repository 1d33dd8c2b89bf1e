"""SB3 DQN (discrete) and TD3 (continuous) train on every task through the vector factory, reproducibly."""

from __future__ import annotations

import pytest
import torch
from stable_baselines3 import DQN, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ranch.envs import TASKS
from sb3_ranch.envs.vector import make_vec_env

TOTAL_TIMESTEPS = 2400  # robot transitions: 400 vector steps of 2 copies x 3 robots
ALGORITHMS = {
    "dqn": (DQN, False, {"target_update_interval": 200, "exploration_fraction": 0.5}),
    "td3": (TD3, True, {"policy_delay": 2}),
}
COMMON = {
    "learning_starts": 600,
    "batch_size": 32,
    "buffer_size": 5000,
    "policy_kwargs": {"net_arch": [32, 32]},
}


def train(algorithm: str, task: str, seed: int) -> tuple[BaseAlgorithm, dict[str, torch.Tensor]]:
    """Train ``TOTAL_TIMESTEPS``; return the model and its initial parameters. The env is not seeded
    itself: ``seed=`` of the SB3 model must seed it (through ``VecEnv.seed``)."""
    algorithm_class, continuous, kwargs = ALGORITHMS[algorithm]
    vec_env = make_vec_env(task, n_envs=2, continuous_actions=continuous, n_cattle=10, max_cycles=150)
    model = algorithm_class("MlpPolicy", vec_env, seed=seed, **COMMON, **kwargs)
    initial = {name: tensor.clone() for name, tensor in model.policy.state_dict().items()}
    model.learn(total_timesteps=TOTAL_TIMESTEPS)
    return model, initial


def parameters_equal(first: dict[str, torch.Tensor], second: dict[str, torch.Tensor]) -> bool:
    return first.keys() == second.keys() and all(torch.equal(first[name], second[name]) for name in first)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("algorithm", list(ALGORITHMS))
def test_training_runs_and_same_seed_gives_identical_parameters(algorithm, task):
    model, initial = train(algorithm, task, seed=0)
    trained = model.policy.state_dict()
    assert model.num_timesteps == TOTAL_TIMESTEPS
    assert model._n_updates > 0 and not parameters_equal(trained, initial)
    assert len(model.ep_info_buffer) >= 2 * 3  # every robot of both copies finished an episode
    rerun, rerun_initial = train(algorithm, task, seed=0)
    assert parameters_equal(rerun_initial, initial)
    assert parameters_equal(rerun.policy.state_dict(), trained)


@pytest.mark.parametrize("algorithm", list(ALGORITHMS))
def test_different_seed_gives_different_parameters(algorithm):
    model, _ = train(algorithm, "herding", seed=0)
    other, _ = train(algorithm, "herding", seed=1)
    assert not parameters_equal(other.policy.state_dict(), model.policy.state_dict())
