"""CPU time to solve CartPole-v1 with the learning check's setup (``tests/algos/test_learning.py``): DDQN and
IDDQN per seed, and IDDQN's CPU time as a ratio of DDQN's on the same seed, measured in this run. This is
where the learning check's time bound lives (the test itself counts timesteps only).

Usage: ``python benchmarks/bench_learning.py [SEED ...]`` (default seed 0); figures in docs/algorithm.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

from sb3_ranch import DDQN, IDDQN

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "algos"))
from test_learning import train_and_evaluate  # noqa: E402  (one setup for the test and this benchmark)


def main(seeds: list[int]) -> None:
    torch.set_num_threads(1)
    for seed in seeds:
        results = {cls.__name__: train_and_evaluate(cls, seed) for cls in (DDQN, IDDQN)}
        for name, result in results.items():
            print(name, seed, {k: round(v, 1) for k, v in result.items()}, flush=True)
        ratio = results["IDDQN"]["cpu_s"] / results["DDQN"]["cpu_s"]
        print(f"seed {seed}: IDDQN / DDQN CPU time {ratio:.2f}x")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seeds", type=int, nargs="*", default=[0], help="training seeds (default 0)")
    main(parser.parse_args().seeds)
