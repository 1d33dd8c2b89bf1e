"""Training throughput: IDDQN and DDQN vs SB3's DQN on the same env, network and batch (target >= 1.0x).

Every algorithm gets the paper's hyperparameters (gamma 0.9, batch 128, lr 0.006, tau 0.01, interval 2,
hidden 32 x 32, buffer 1e5) and SB3's train_freq 4 / gradient_steps 1; the only differences are the target
(DDQN, eq. (7)), the replay buffer (IDDQN: TS value buffer, eqs. (3)-(6)) and the adaptive target update;
DDQN and IDDQN also apply the target's Polyak update fused (``fused_polyak_update``, bit-identical to SB3's).
Runs are interleaved (DQN, DDQN, IDDQN, DQN, ...) so a load change on the machine hits all of them; the
median over repeats of CPU-time throughput (``time.process_time``, immune to other processes) and of wall
time are printed with the ratios to DQN.

Usage: ``python benchmarks/bench_training.py [--env cartpole|patrol] [--steps 20000] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import torch
from stable_baselines3 import DQN
from stable_baselines3.common.env_util import make_vec_env as make_gym_vec_env
from stable_baselines3.common.vec_env import VecEnv

from sb3_ranch import DDQN, IDDQN

PAPER = {
    "learning_rate": 6e-3,
    "buffer_size": 100_000,
    "batch_size": 128,
    "tau": 0.01,
    "gamma": 0.9,
    "target_update_interval": 2,
    "policy_kwargs": {"net_arch": [32, 32]},
    "learning_starts": 1000,
    "train_freq": 4,
    "gradient_steps": 1,
}
ALGORITHMS: dict[str, type[DQN]] = {"DQN": DQN, "DDQN": DDQN, "IDDQN": IDDQN}


def env_factory(name: str) -> Callable[[int], VecEnv]:
    if name == "cartpole":
        return lambda seed: make_gym_vec_env("CartPole-v1", n_envs=1, seed=seed)
    from sb3_ranch.envs import make_vec_env

    return lambda seed: make_vec_env(name, n_envs=1, seed=seed)


def measure(algo: type[DQN], make_env: Callable[[int], VecEnv], steps: int, seed: int) -> tuple[float, float]:
    """Transitions per second (CPU time, wall time) of ``learn(steps)`` after ``learning_starts``."""
    model = algo("MlpPolicy", make_env(seed), seed=seed, **PAPER)
    model.learn(PAPER["learning_starts"] + 500)  # warm-up: buffer filled, training running
    cpu, wall = time.process_time(), time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.process_time() - cpu), steps / (time.perf_counter() - wall)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--env", default="cartpole", help="cartpole, or a ranch task: patrol/interception/herding"
    )
    parser.add_argument("--steps", type=int, default=20_000, help="timed transitions per run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    make_env = env_factory(args.env)
    results: dict[str, list[tuple[float, float]]] = {name: [] for name in ALGORITHMS}
    for repeat in range(args.repeats):
        for name, algo in ALGORITHMS.items():
            results[name].append(measure(algo, make_env, args.steps, seed=repeat))
    cpu = {name: statistics.median(r[0] for r in runs) for name, runs in results.items()}
    wall = {name: statistics.median(r[1] for r in runs) for name, runs in results.items()}
    print(f"env={args.env} steps={args.steps} repeats={args.repeats} (median transitions/s)")
    print(f"{'algorithm':<8} {'cpu/s':>9} {'ratio':>6} {'wall/s':>9} {'ratio':>6}")
    for name in ALGORITHMS:
        print(
            f"{name:<8} {cpu[name]:9.0f} {cpu[name] / cpu['DQN']:6.2f} "
            f"{wall[name]:9.0f} {wall[name] / wall['DQN']:6.2f}"
        )


if __name__ == "__main__":
    main()
