"""Real learning check: DDQN and IDDQN solve CartPole-v1 (deterministic evaluation mean >= 195) in under two
minutes of CPU time.

Training stops early once a deterministic evaluation (10 episodes) reaches :data:`STOP_AT`; the verdict is a
separate 20-episode deterministic evaluation on other seeds. The hyperparameters are CartPole's (RL-Zoo-like:
gamma 0.99, hard target updates), not the paper's ranch values. Figures measured over seeds are in
docs/algorithm.md ("Learning check").
"""

from __future__ import annotations

import time

import pytest
from stable_baselines3.common.callbacks import EvalCallback, StopTrainingOnRewardThreshold
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_ranch import DDQN, IDDQN

pytestmark = pytest.mark.slow

CARTPOLE = {
    "learning_rate": 1e-3,
    "batch_size": 64,
    "buffer_size": 50_000,
    "learning_starts": 1000,
    "gamma": 0.99,
    "tau": 1.0,
    "target_update_interval": 256,
    "train_freq": 16,
    "gradient_steps": 16,
    "exploration_fraction": 0.1,
    "exploration_final_eps": 0.02,
    "policy_kwargs": {"net_arch": [64, 64]},
}
N_ENVS = 4
MAX_TIMESTEPS = 60_000
STOP_AT = 250
SOLVED = 195
CPU_SECONDS = 120


def train_and_evaluate(model_class: type, seed: int = 0) -> dict[str, float]:
    """Train with early stopping, then evaluate 20 deterministic episodes on fresh seeds."""
    cpu, wall = time.process_time(), time.perf_counter()
    model = model_class(
        "MlpPolicy", make_vec_env("CartPole-v1", n_envs=N_ENVS, seed=seed), seed=seed, **CARTPOLE
    )
    early_stop = EvalCallback(
        make_vec_env("CartPole-v1", n_envs=1, seed=seed + 1000),
        n_eval_episodes=10,
        eval_freq=1000,  # vector steps: every 4000 transitions
        deterministic=True,
        callback_on_new_best=StopTrainingOnRewardThreshold(STOP_AT),
    )
    model.learn(MAX_TIMESTEPS, callback=early_stop)
    mean_reward, _ = evaluate_policy(
        model, make_vec_env("CartPole-v1", n_envs=1, seed=seed + 2000), n_eval_episodes=20, deterministic=True
    )
    return {
        "steps": model.num_timesteps,
        "mean_reward": float(mean_reward),
        "cpu_s": time.process_time() - cpu,
        "wall_s": time.perf_counter() - wall,
    }


@pytest.mark.timeout(900)
@pytest.mark.parametrize("model_class", [DDQN, IDDQN])
def test_solves_cartpole_in_under_two_minutes(model_class) -> None:
    result = train_and_evaluate(model_class, seed=0)
    assert result["mean_reward"] >= SOLVED, f"{model_class.__name__}: {result}"
    assert result["cpu_s"] < CPU_SECONDS, f"{model_class.__name__}: {result}"


if __name__ == "__main__":  # the figures of docs/algorithm.md: python tests/algos/test_learning.py 0 1 2
    import sys

    import torch

    torch.set_num_threads(1)
    for model_class in (DDQN, IDDQN):
        for seed in map(int, sys.argv[1:] or ["0"]):
            print(model_class.__name__, seed, train_and_evaluate(model_class, seed), flush=True)
