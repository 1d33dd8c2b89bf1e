"""The adaptive target rule over the first timesteps of a default IDDQN run (docs/algorithm.md, "Target
update"): the Polyak coefficient in force and the rule's failure rate at fixed points of the run, per task.

    python studies/tau_trace.py --json results_record/studies/tau_trace.json    # trains, about 4 CPU-min
    python studies/tau_trace.py --from-json results_record/studies/tau_trace.json  # the table, nothing run

Each task trains ``sb3-ranch train --algo IDDQN --task T --seed 0``'s run (the shipped file, no evaluation)
for ``--timesteps`` and reads ``model.tau`` and the rule's state (:class:`~sb3_ranch.algos.target_update.
AdaptiveTargetUpdate`) whenever the run passes one of the points; the run's TensorBoard file logs the same
values as ``train/target_tau``.
"""

from __future__ import annotations

import argparse
from typing import Any

import torch
from stable_baselines3.common.callbacks import BaseCallback

from sb3_ranch.experiments.script_records import add_record_options, read_record, write_record
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model, source_commit

TASKS = ("patrol", "interception", "herding")
#: the points of the run at which the rule is read (timesteps)
POINTS = (12_000, 36_000, 60_000, 84_000, 120_000)


class _Trace(BaseCallback):
    """Reads the rule's state at the first step at or past each point (after the first training phase)."""

    def __init__(self, points: tuple[int, ...]) -> None:
        super().__init__()
        self.points, self.rows = list(points), []

    def _on_step(self) -> bool:
        rule = self.model.target_update_rule
        if self.points and self.num_timesteps >= self.points[0] and rule.failure_rate is not None:
            self.rows.append(
                {"timesteps": self.num_timesteps, "tau": self.model.tau, "failure_rate": rule.failure_rate}
            )
            self.points.pop(0)
        return True


def trace(task: str, seed: int, points: tuple[int, ...]) -> dict[str, Any]:
    """One task's record: the configured tau and its bounds, the complexity, the rule at every point."""
    model = build_model(resolve_run(RunSpec("IDDQN", task, seed, points[-1], eval_episodes=0)))
    rule = model.target_update_rule
    if rule is None:
        raise ValueError(f"{task}: IDDQN's file turns the adaptive target rule off; nothing to trace")
    callback = _Trace(points)
    model.learn(points[-1], callback=callback)
    return {
        "task": task,
        "seed": seed,
        "tau": rule.tau_base,
        "tau_bounds": [rule.tau_min, rule.tau_max],
        "complexity": rule.complexity,
        "points": callback.rows,
    }


def table(record: dict[str, Any]) -> str:
    """The record's table and its provenance line."""
    points = " / ".join(f"{p // 1000}k" for p in record["points"])
    lines = [
        f"| task | configured tau (bounds) | complexity c | tau at {points} "
        "| failure rate f at the same points |",
        "|---|---|---|---|---|",
    ]
    for row in record["rows"]:
        low, high = row["tau_bounds"]
        taus = " / ".join(f"{p['tau']:.3g}" for p in row["points"])
        failures = " / ".join(f"{p['failure_rate']:.2f}" for p in row["points"])
        bounds = f"{row['tau']:g} ({low:g}-{high:g})"
        lines.append(f"| {row['task']} | {bounds} | {row['complexity']:.3g} | {taus} | {failures} |")
    lines.append(
        f"\nMeasured with: `python studies/tau_trace.py`, IDDQN's shipped file, seed "
        f"{record['rows'][0]['seed']}, one torch thread; commit {record['commit']}."
    )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS))
    parser.add_argument("--seed", type=int, default=0)
    add_record_options(parser, "train nothing")
    args = parser.parse_args()
    if args.from_json is not None:
        print(table(read_record(parser, args, {"commit", "points", "rows"})))
        return
    torch.set_num_threads(1)
    record = {
        "commit": source_commit(),
        "points": list(POINTS),
        "rows": [trace(task, args.seed, POINTS) for task in args.tasks],
    }
    print(table(record))
    if args.json is not None:
        write_record(record, args.json)


if __name__ == "__main__":
    main()
