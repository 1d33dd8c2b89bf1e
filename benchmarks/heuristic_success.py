"""Heuristic vs uniformly random success over seeded episodes, per task (figures for docs/environments.md).

    python benchmarks/heuristic_success.py                  # 100 episodes per task and policy, Discrete(9)
    python benchmarks/heuristic_success.py --continuous     # the same with Box(-1, 1, (2,)) actions
    python benchmarks/heuristic_success.py --episodes 20 --tasks herding

Episode ``k`` uses ``reset(seed=SEED + k)`` with the default ``SEED = 1000`` (CI's tests use other seeds).
Prints the success rate with a 95 % Wilson interval, and over the successful episodes the mean task
completion time (s) and the mean per-robot path length (m), plus the mean team return of all episodes.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from sb3_ranch.envs import TASKS
from sb3_ranch.envs.heuristics import RandomPolicy, make_heuristic, run_episodes


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def summarise(task: str, name: str, result: dict[str, np.ndarray], seconds: float) -> str:
    success = result["is_success"].astype(bool)
    n, k = len(success), int(success.sum())
    low, high = wilson(k, n)
    tct = result["completion_time"][success].mean() if k else float("nan")
    path = result["team_path_length"][success].mean() if k else float("nan")
    return (
        f"| {task} | {name} | {k}/{n} = {k / n:.0%} | [{low:.0%}, {high:.0%}] | {tct:.1f} | {path:.1f} "
        f"| {result['team_return'].mean():.1f} | {seconds:.0f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--continuous", action="store_true", help="Box(-1, 1, (2,)) actions")
    args = parser.parse_args()
    mode = "continuous" if args.continuous else "discrete"
    last = args.seed + args.episodes - 1
    print(f"{args.episodes} episodes per row, seeds {args.seed}..{last}, {mode} actions")
    print("| task | policy | success | 95 % CI | TCT (s) | path/robot (m) | team return | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for task in args.tasks:
        for name, policy in (("heuristic", make_heuristic(task)), ("random", RandomPolicy(args.seed))):
            start = time.perf_counter()
            result = run_episodes(task, policy, args.episodes, args.seed, continuous_actions=args.continuous)
            print(summarise(task, name, result, time.perf_counter() - start), flush=True)


if __name__ == "__main__":
    main()
