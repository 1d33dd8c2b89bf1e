"""CPU time to solve CartPole-v1 with the learning check's setup (``tests/algos/test_learning.py``): DDQN and
IDDQN per seed, and IDDQN's CPU time as a ratio of DDQN's on the same seed, measured in this run. This is
where the learning check's time bound lives (the test itself counts timesteps only).

Usage: ``python benchmarks/bench_learning.py [SEED ...] [--json RECORD]`` (default seed 0);
``--from-json RECORD`` prints a record's table without training. Figures in docs/algorithm.md.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

import torch

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.experiments.script_records import add_record_options, read_record, write_record
from sb3_ranch.experiments.training import source_commit

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "algos"))
from test_learning import train_and_evaluate  # noqa: E402  (one setup for the test and this benchmark)


def measure(seeds: list[int]) -> dict[str, Any]:
    """Train both classes per seed; print each result and the seed's CPU ratio; return the record."""
    torch.set_num_threads(1)
    record: dict[str, Any] = {"commit": source_commit(), "load_average_start": os.getloadavg()[0], "rows": []}
    for seed in seeds:
        results = {cls.__name__: train_and_evaluate(cls, seed) for cls in (DDQN, IDDQN)}
        for name, result in results.items():
            print(name, seed, {k: round(v, 1) for k, v in result.items()}, flush=True)
            record["rows"].append({"class": name, "seed": seed, **result})
        ratio = results["IDDQN"]["cpu_s"] / results["DDQN"]["cpu_s"]
        print(f"seed {seed}: IDDQN / DDQN CPU time {ratio:.2f}x")
    record["load_average_end"] = os.getloadavg()[0]
    return record


def table(record: dict[str, Any]) -> str:
    """The record's table, one line per class and seed, and its provenance line."""
    lines = [
        "| class | seed | steps to stop | final 20-episode mean | CPU s | wall s |",
        "|---|---|---|---|---|---|",
    ]
    for row in sorted(record["rows"], key=lambda row: (row["class"], row["seed"])):
        lines.append(
            f"| {row['class']} | {row['seed']} | {row['steps']} | {row['mean_reward']:.1f} | "
            f"{row['cpu_s']:.1f} | {row['wall_s']:.1f} |"
        )
    load = f"{record['load_average_start']:.1f} -> {record['load_average_end']:.1f}"
    lines.append(
        f"\nMeasured with: `python benchmarks/bench_learning.py`, one torch thread, load average {load}; "
        f"commit {record['commit']}."
    )
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seeds", type=int, nargs="*", default=[0], help="training seeds (default 0)")
    add_record_options(parser, "train nothing")
    args = parser.parse_args()
    if args.from_json is not None:
        print(table(read_record(parser, args, {"commit", "rows"})))
    else:
        measured = measure(args.seeds)
        print(table(measured))
        if args.json is not None:
            write_record(measured, args.json)
