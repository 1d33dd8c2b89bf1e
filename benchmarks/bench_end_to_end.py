"""End-to-end training throughput: SB3 timesteps per CPU-second of a ranch run with the tuned defaults.

Usage::

    python benchmarks/bench_end_to_end.py [--algo IDDQN] [--tasks interception patrol] [--timesteps 60000]
                                          [--profile]

Each run is built exactly as ``sb3-ranch train --algo ALGO --task TASK`` builds it (``zoo_hparams``
hyperparameters and env kwargs: shaped reward, decision interval 5 / 10, 4 env copies x 3 robots = 12 SB3
envs, seed 0) and ``model.learn(TIMESTEPS)`` is timed in CPU time of this process (``time.process_time``,
one torch thread). Printed per task: SB3 timesteps per CPU-second, and the same rate relative to mpe2
``simple_tag_v4`` raw env steps per CPU-second timed in the same process (a machine-speed reference, so runs
on differently loaded machines can be compared), and a SHA-256 of the trained policy parameters (equal
digests: the two code versions trained bit-identically). ``--profile`` adds a cProfile breakdown: the share of
the learn time spent in the ranch env's ``step``, in the vector layers on top of it, in ``train()`` and in
``predict``.
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import pstats
import time

import numpy as np
import torch
from mpe2 import simple_tag_v4

from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model


def simple_tag_rate(n_steps: int = 3000, seed: int = 0) -> float:
    """Raw ``simple_tag_v4`` env steps per CPU-second under seeded random actions (resets included)."""
    env = simple_tag_v4.parallel_env(max_cycles=500)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    actions = rng.integers(5, size=(n_steps, len(env.possible_agents)))
    start = time.process_time()
    for step in range(n_steps):
        _, _, terminations, truncations, _ = env.step(
            dict(zip(env.possible_agents, actions[step], strict=True))
        )
        if any(terminations.values()) or any(truncations.values()):
            env.reset()
    return n_steps / (time.process_time() - start)


def parameter_digest(model: torch.nn.Module) -> str:
    """SHA-256 over the policy's parameters (online and target network) in ``state_dict`` order."""
    digest = hashlib.sha256()
    for name, tensor in model.state_dict().items():
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().numpy().tobytes())
    return digest.hexdigest()


def cumulative_share(stats: pstats.Stats, total: float, needle: str) -> float:
    """Largest cumulative time of the functions whose ``file:function`` contains ``needle``, / ``total``."""
    best = 0.0
    for (filename, _, function), (_, _, _, cumulative, _) in stats.stats.items():
        if needle in f"{filename}:{function}":
            best = max(best, cumulative)
    return best / total


def time_run(algo: str, task: str, timesteps: int, profile: bool) -> tuple[float, str, dict[str, float]]:
    """(SB3 timesteps per CPU-second of ``learn``, parameter digest, profile shares)."""
    spec = RunSpec(algorithm=algo, task=task, seed=0, n_timesteps=timesteps, eval_episodes=0)
    model = build_model(resolve_run(spec), device="cpu")
    profiler = cProfile.Profile() if profile else None
    start = time.process_time()
    if profiler is not None:
        profiler.enable()
    model.learn(total_timesteps=timesteps)
    if profiler is not None:
        profiler.disable()
    seconds = time.process_time() - start
    shares: dict[str, float] = {}
    if profiler is not None:
        stats = pstats.Stats(profiler)
        total = stats.total_tt
        shares = {
            "vector step_wait": cumulative_share(stats, total, "vector.py:step_wait"),
            "ranch env step": cumulative_share(stats, total, "base.py:step"),
            "train()": cumulative_share(stats, total, ":train"),
            "predict": cumulative_share(stats, total, "policies.py:predict"),
        }
    return model.num_timesteps / seconds, parameter_digest(model.policy), shares


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="IDDQN", help="comparison row (zoo_hparams file)")
    parser.add_argument("--tasks", nargs="+", default=["interception", "patrol"], help="tasks to run")
    parser.add_argument("--timesteps", type=int, default=60_000, help="SB3 timesteps per run")
    parser.add_argument("--profile", action="store_true", help="cProfile breakdown (slows the run down)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    reference = simple_tag_rate()
    print(f"algo={args.algo} timesteps={args.timesteps} simple_tag_v4 raw: {reference:.0f} env steps/CPU-s\n")
    print("| task | SB3 timesteps / CPU-s | per simple_tag step/s | policy SHA-256 |")
    print("| --- | --- | --- | --- |")
    for task in args.tasks:
        rate, digest, shares = time_run(args.algo, task, args.timesteps, args.profile)
        print(f"| {task} | {rate:.0f} | {rate / reference:.3f} | {digest[:16]} |")
        if shares:
            print("  profile: " + ", ".join(f"{name} {share:.0%}" for name, share in shares.items()))
    print(f"\nsimple_tag_v4 after the runs: {simple_tag_rate():.0f} env steps/CPU-s")


if __name__ == "__main__":
    main()
