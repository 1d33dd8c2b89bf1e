"""Real learning check: DDQN and IDDQN solve CartPole-v1 (deterministic evaluation mean >= 195) within
:data:`MAX_TIMESTEPS` timesteps. The check counts timesteps, not seconds (no timed unit test); the CPU time
of the same setup is measured by ``benchmarks/bench_learning.py``.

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
def test_solves_cartpole_within_the_timestep_budget(model_class) -> None:
    result = train_and_evaluate(model_class, seed=0)
    assert result["mean_reward"] >= SOLVED, f"{model_class.__name__}: {result}"
    assert result["steps"] <= MAX_TIMESTEPS, f"{model_class.__name__}: {result}"
