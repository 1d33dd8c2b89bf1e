"""Scripted controllers' success over seeded episodes, per task (figures for docs/environments.md).

    python benchmarks/heuristic_success.py                  # heuristic vs random, 100 episodes, Discrete(9)
    python benchmarks/heuristic_success.py --continuous     # the same with Box(-1, 1, (2,)) actions
    python benchmarks/heuristic_success.py --episodes 20 --tasks herding
    python benchmarks/heuristic_success.py --rows follower greedy claim --episodes 50 --seed 7000 --tuned
    python benchmarks/heuristic_success.py --json results_record/heuristic_success/discrete.json
    python benchmarks/heuristic_success.py --from-json results_record/heuristic_success/discrete.json

Episode ``k`` uses ``reset(seed=SEED + k)`` with the default ``SEED = 1000`` (CI's tests use other seeds).
Rows: ``heuristic`` (reads the true state), ``random``, and the observation-reading controllers of
``sb3_ranch.envs.scripted``: ``follower`` (at ``role_hints="direction"``; herding ``"target"``, as the
tuned files), ``greedy`` and ``claim`` (at ``--role-hints``, default ``"none"``). ``--tuned`` plays every
row with the tuned files' env kwargs but their hints (``sb3_ranch.envs.fingerprint.TUNED``: decision
interval 5, 5, 10 control steps, shaped reward, agent id). Prints the success rate with a 95 %
Wilson interval, over the successful episodes the mean task completion time (s) and per-robot path length
(m), the mean team return of all episodes, and the coordination metrics ``distinct_targets`` and
``heading_to_targets``
(:mod:`sb3_ranch.envs.core.coverage`) over all episodes. ``--json`` also writes these per-row figures with
the settings and the source commit; ``--from-json`` prints the same table from such a record without
playing (the tables in docs/environments.md are the committed records', ``tests/test_heuristic_success.py``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs.core.coverage import CoordinationTally
from sb3_ranch.envs.episodes import run_episode
from sb3_ranch.envs.fingerprint import TUNED
from sb3_ranch.envs.heuristics import RandomPolicy, make_heuristic
from sb3_ranch.envs.scripted import make_controller
from sb3_ranch.experiments.training import source_commit

ROWS = ("heuristic", "random", "follower", "greedy", "claim")
COORDINATION = ("distinct_targets", "heading_to_targets")


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def row_policy(row: str, task: str, seed: int) -> Any:
    """The controller of ``row`` for ``task``."""
    if row == "heuristic":
        return make_heuristic(task)
    if row == "random":
        return RandomPolicy(seed)
    return make_controller(row, task)


def row_hints(row: str, task: str, role_hints: str) -> str:
    """The level a row plays at: the follower reads the tuned files' hint, the others ``role_hints``."""
    if row == "follower":
        return "target" if task == "herding" else "direction"
    return role_hints


class DecisionScores:
    """``run_episode``'s ``on_step`` hook: scores every decision with the coordination tally of
    :mod:`sb3_ranch.envs.core.coverage`, from the robots' positions before and after it (at every level;
    the entity levels' envs report the same metrics in their infos)."""

    def __init__(self) -> None:
        self.tally = CoordinationTally()
        self._before: tuple[np.ndarray, ...] | None = None

    def __call__(self, env: Any) -> None:
        e = env.unwrapped
        if self._before is not None:
            start, points, is_open = self._before
            self.tally.add(start, e.pasture.robot_pos, points, is_open)
        self._before = (e.pasture.robot_pos.copy(), *(np.array(a) for a in e.coordination_targets()))


def play(task: str, policy: Any, n: int, seed: int, **env_kwargs: Any) -> dict[str, np.ndarray]:
    """``n`` episodes from ``seed``: success, completion time, path, team return, coordination metrics."""
    env = make_parallel_env(task, **env_kwargs)
    rows = []
    for episode in range(n):
        scores = DecisionScores()
        e = run_episode(env, policy.act, seed + episode, on_step=scores)
        coordination = [scores.tally.metrics().get(key, np.nan) for key in COORDINATION]
        rows.append((e.success, e.completion_time, e.path_length, e.team_return, *coordination))
    env.close()
    keys = ("is_success", "completion_time", "team_path_length", "team_return", *COORDINATION)
    return dict(zip(keys, np.array(rows, dtype=np.float64).T, strict=True))


def _mean_or_none(values: np.ndarray) -> float | None:
    """The mean of the finite values, ``None`` (JSON ``null``) if there is none."""
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else None


def row_figures(task: str, name: str, result: dict[str, np.ndarray]) -> dict[str, Any]:
    """One row's figures: completion time and path over the successful episodes, the rest over all."""
    success = result["is_success"].astype(bool)
    return {
        "task": task,
        "policy": name,
        "episodes": int(success.size),
        "successes": int(success.sum()),
        "completion_time": _mean_or_none(result["completion_time"][success]),
        "path_per_robot": _mean_or_none(result["team_path_length"][success]),
        "team_return": _mean_or_none(result["team_return"]),
        **{key: _mean_or_none(result[key]) for key in COORDINATION},
    }


HEADER = (
    "| task | policy | success | 95 % CI | TCT (s) | path / robot (m) | team return | `distinct_targets` "
    "| `heading_to_targets` |\n|---|---|---|---|---|---|---|---|---|"
)


def _cell(value: float | None, digits: int) -> str:
    """A figure with ``digits`` decimals, ``-`` where there is none."""
    return "-" if value is None else f"{value:.{digits}f}"


def table_line(row: dict[str, Any]) -> str:
    """One row's table line: success with its 95 % Wilson interval, then the figures."""
    n, k = row["episodes"], row["successes"]
    low, high = wilson(k, n)
    cells = [
        row["task"], row["policy"], f"{k}/{n} = {k / n:.0%}", f"[{low:.0%}, {high:.0%}]",
        _cell(row["completion_time"], 1), _cell(row["path_per_robot"], 1), _cell(row["team_return"], 1),
        *(_cell(row[key], 2) for key in COORDINATION),
    ]  # fmt: skip
    return "| " + " | ".join(cells) + " |"


def tuned_kwargs(task: str) -> dict[str, Any]:
    """The tuned files' env kwargs of ``task`` without their hints (``--tuned``)."""
    return {k: v for k, v in TUNED[task].items() if not k.startswith("obs_role")}


def provenance(record: dict[str, Any]) -> str:
    """The record's settings as one line under its table."""
    settings = record["settings"]
    first, n = settings["seed"], settings["episodes"]
    env = "the env's defaults"
    if settings["tuned"]:
        per_task = settings["env_kwargs"].items()
        env = "env kwargs " + "; ".join(
            f"{task} " + ", ".join(f"{key}={value}" for key, value in kwargs.items())
            for task, kwargs in per_task
        )
    leveled = any(row["policy"].startswith(("greedy", "claim")) for row in record["rows"])
    level = f", greedy / claim at role_hints={settings['role_hints']}" if leveled else ""
    return (
        f"Measured with: {n} episodes per row, env seeds {first}-{first + n - 1}, {settings['actions']} "
        f"actions, {env}{level}; commit {settings['commit']}."
    )


def table(record: dict[str, Any]) -> str:
    """The Markdown table of a ``--json`` record, with its provenance line."""
    lines = [HEADER, *(table_line(row) for row in record["rows"])]
    return "\n".join(lines) + "\n\n" + provenance(record)


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Plays every row on every task; prints each table line as it is measured (and its wall time to
    stderr) and returns the record."""
    settings = {
        "episodes": args.episodes,
        "seed": args.seed,
        "actions": "continuous" if args.continuous else "discrete",
        "tuned": args.tuned,
        "role_hints": args.role_hints,
        "env_kwargs": {task: tuned_kwargs(task) for task in args.tasks} if args.tuned else {},
        "commit": source_commit(),
    }
    print(HEADER, flush=True)
    rows = []
    for task in args.tasks:
        tuned = settings["env_kwargs"].get(task, {})
        for row in args.rows:
            hints = row_hints(row, task, args.role_hints)
            start = time.perf_counter()
            result = play(
                task, row_policy(row, task, args.seed), args.episodes, args.seed,
                continuous_actions=args.continuous, role_hints=hints, **tuned,
            )  # fmt: skip
            name = f"{row} ({hints})" if row in ("follower", "greedy", "claim") else row
            rows.append(row_figures(task, name, result))
            print(table_line(rows[-1]), flush=True)
            print(f"{task} {name}: {time.perf_counter() - start:.0f} s wall", file=sys.stderr)
    record = {"settings": settings, "rows": rows}
    print("\n" + provenance(record))
    return record


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--rows", nargs="+", default=["heuristic", "random"], choices=ROWS)
    parser.add_argument("--role-hints", default="none", help="level of the greedy / claim rows")
    parser.add_argument("--tuned", action="store_true", help="the tuned files' env kwargs, hints aside")
    parser.add_argument("--continuous", action="store_true", help="Box(-1, 1, (2,)) actions")
    parser.add_argument("--json", type=Path, help="also write the record (settings, commit, rows) here")
    parser.add_argument("--from-json", type=Path, help="print the table of a --json record; play nothing")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.from_json is not None:
        record = json.loads(args.from_json.read_text(encoding="utf-8")) if args.from_json.is_file() else None
        if not isinstance(record, dict) or not {"settings", "rows"} <= set(record):
            parser.error(
                f"--from-json: {args.from_json} is missing or not a heuristic_success record (settings, rows)"
            )
        print(table(record))
        return
    record = measure(args)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
