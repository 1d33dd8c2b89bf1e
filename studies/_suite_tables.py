"""The standard suite's tables (``studies/standard_suite.py``): results, diagnosis and the record file.

:func:`table` gives per task and row the IQM of the final returns with a 95 % stratified bootstrap
interval, the solve rate, the median timesteps to threshold and the exact rank-sum p against the reference
row; :func:`diagnosis_table` the seed means of the replay probe (``studies/_replay_probe.py``);
:func:`curve_data` / :func:`write_figure` the learning curves; :func:`write_record` / :func:`read_record`
the JSON record all of them rebuild from; :func:`measured_with` the provenance line under each table and
:func:`tables_text` both tables with it, as the script prints them and the docs show them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.experiments.results import optimizer_label
from sb3_ranch.experiments.stats import iqm, ranksum_test, stratified_bootstrap_ci


def summary_rows(results: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One flat line per run (row, task, seed, budget, final greedy return, timesteps to threshold)."""
    return [
        {
            "row": r["spec"]["row"],
            "task": r["spec"]["task"],
            "seed": r["spec"]["seed"],
            "budget": r["spec"]["n_timesteps"],
            "final_return": r["final_return"],
            "timesteps_to_threshold": r["timesteps_to_threshold"],
            "cpu_s": r["cpu_s"],
            "commit": r["commit"],
        }
        for r in results
    ]


def curve_data(results: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Per row and task, the curve's timesteps and the per-seed greedy returns at them, the input of
    :func:`sb3_ranch.experiments.charts.learning_curves`; a cell's runs must share their evaluation points."""
    cells: dict[str, dict[str, list[Mapping[str, Any]]]] = {}
    for result in results:
        cells.setdefault(result["spec"]["row"], {}).setdefault(result["spec"]["task"], []).append(result)
    data: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for row, per_task in sorted(cells.items()):
        for task, cell in per_task.items():
            points = [
                np.asarray(r["curve"], dtype=float) for r in sorted(cell, key=lambda r: r["spec"]["seed"])
            ]
            steps = points[0][:, 0]
            if any(p.shape != points[0].shape or not np.array_equal(p[:, 0], steps) for p in points):
                raise ValueError(f"{task} {row}: the runs' curves have different evaluation points")
            data.setdefault(row, {})[task] = (steps, np.stack([p[:, 1] for p in points]))
    return data


def write_figure(results: Sequence[Mapping[str, Any]], path: Path | None) -> None:
    """The learning curves (mean and min-max over seeds), one panel per task, the threshold dashed."""
    if path is None:
        return
    from sb3_ranch.experiments.charts import learning_curves  # matplotlib only when a figure is asked for

    thresholds = {r["spec"]["task"]: float(r["spec"]["threshold"]) for r in results}
    learning_curves(
        curve_data(results),
        sorted(thresholds),
        path,
        reference_lines={"threshold": thresholds},
        ylabel="greedy return per episode",
        xlabel="timesteps",
    )


def write_record(results: Sequence[Mapping[str, Any]], path: Path) -> None:
    """The runs' results (spec, final and per-episode returns, curve, replay figures, commit; ~1.3 kB per
    run), sorted by task, row and seed, as one JSON list: what :func:`table` needs to rebuild the table."""
    ordered = sorted(results, key=lambda r: (r["spec"]["task"], r["spec"]["row"], r["spec"]["seed"]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(ordered, indent=1) + "\n")


def read_record(path: Path) -> list[dict[str, Any]]:
    """The results :func:`write_record` wrote (``inf`` for never reaching the threshold survives JSON)."""
    return json.loads(path.read_text())


def table(results: Sequence[Mapping[str, Any]], reference: str) -> str:
    """The Markdown table: IQM [95 % CI], solve rate, median timesteps to threshold, p vs ``reference``."""
    by_cell: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for result in results:
        by_cell.setdefault((result["spec"]["task"], result["spec"]["row"]), []).append(result)
    lines = [
        "| task | row | seeds | final return per seed | IQM [95 % CI] | solved | median timesteps to "
        f"threshold | p vs {reference} |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (task, row), cell in sorted(by_cell.items()):
        cell = sorted(cell, key=lambda r: r["spec"]["seed"])
        scores = [r["final_return"] for r in cell]
        interval = stratified_bootstrap_ci([scores])
        solved = sum(r["solved"] for r in cell)
        median = float(np.median([r["timesteps_to_threshold"] for r in cell]))
        ref = [r["final_return"] for r in by_cell.get((task, reference), [])]
        p = ranksum_test(scores, ref).pvalue if ref and row != reference else math.nan
        lines.append(
            f"| {task} | {row} | {len(cell)} | {' / '.join(f'{s:.0f}' for s in scores)} | "
            f"{float(iqm(scores)):.1f} [{interval.low:.1f}, {interval.high:.1f}] | {solved}/{len(cell)} | "
            f"{'>budget' if math.isinf(median) else f'{median / 1000:.0f}k'} | "
            f"{'-' if math.isnan(p) else f'{p:.4f}'} |"
        )
    return "\n".join(lines)


#: (column, replay figure) of the diagnosis table: what each row's buffer kept and replayed
REPLAY_COLUMNS = (
    ("ER size", "er_size"),
    ("terminal share: stream / ER", ("terminal_staged_share", "er_terminal_share")),
    ("terminal kept", "terminal_kept"),
    ("replay ratio", "replay_ratio"),
    ("sample age", "sample_age_mean"),
    ("sampled priority / ER mean", "sampled_priority_lift"),
    ("tau at the end", "tau_final"),
)


def _replay_value(result: Mapping[str, Any], key: str) -> float:
    source = result if key == "tau_final" else result.get("replay", {})
    return float(source.get(key, math.nan))


def diagnosis_table(results: Sequence[Mapping[str, Any]]) -> str:
    """Per task and row, the seed mean of the replay probe's figures (``studies/_replay_probe.py``; rows
    without the TS buffer show the ER's size and terminal share only) beside the final return."""
    by_cell: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for result in results:
        by_cell.setdefault((result["spec"]["task"], result["spec"]["row"]), []).append(result)
    header = " | ".join(name for name, _ in REPLAY_COLUMNS)
    lines = [
        f"| task | row | seeds | final return | {header} |",
        "|---|---|---|---|" + "---|" * len(REPLAY_COLUMNS),
    ]

    def mean(cell: list[Mapping[str, Any]], key: str) -> str:
        values = [v for v in (_replay_value(r, key) for r in cell) if not math.isnan(v)]
        if not values:
            return "-"
        value = float(np.mean(values))
        return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3g}"

    for (task, row), cell in sorted(by_cell.items()):
        columns = [
            " / ".join(mean(cell, k) for k in key) if isinstance(key, tuple) else mean(cell, key)
            for _, key in REPLAY_COLUMNS
        ]
        final = float(np.mean([r["final_return"] for r in cell]))
        lines.append(f"| {task} | {row} | {len(cell)} | {final:.1f} | {' | '.join(columns)} |")
    return "\n".join(lines)


def measured_with(results: Sequence[Mapping[str, Any]]) -> str:
    """One line from the runs' records: where the hyperparameters come from, the rows of each class and
    optimizer (:func:`sb3_ranch.experiments.results.optimizer_label` of the resolved hyperparameters), the
    budget per task, seeds, evaluation episodes and commits (``git describe``, as recorded)."""
    groups: dict[tuple[str, str], set[str]] = {}
    for r in results:
        key = (str(r["spec"]["algo"]), str(optimizer_label(r["spec"]["hyperparams"])))
        groups.setdefault(key, set()).add(r["spec"]["row"])
    described = [
        f"class {algo} with {optimizer}: rows {', '.join(sorted(rows))}"
        for (algo, optimizer), rows in sorted(groups.items())
    ]
    budgets: dict[str, set[int]] = {}
    for r in sorted(results, key=lambda r: r["spec"]["task"]):
        budgets.setdefault(r["spec"]["task"], set()).add(int(r["spec"]["n_timesteps"]))
    budget_text = ", ".join(
        f"{' / '.join(f'{b:,}' for b in sorted(values))} ({task})" for task, values in budgets.items()
    )
    seeds = sorted({int(r["spec"]["seed"]) for r in results})
    episodes = sorted({int(r["spec"]["eval_episodes"]) for r in results})
    commits = sorted({str(r.get("commit")) for r in results})
    return (
        "Measured with: rl_zoo3's `hyperparams/dqn.yml` entry of each task plus the row's overrides in "
        f"`studies/standard_suite.yml` (resolved in each run's `spec.hyperparams`); {'; '.join(described)}; "
        f"{budget_text or '–'} timesteps per run, seeds {seeds}, "
        f"{', '.join(map(str, episodes))} greedy evaluation episodes per run; commit {', '.join(commits)}."
    )


def tables_text(results: Sequence[Mapping[str, Any]], reference: str) -> str:
    """The results table and the diagnosis table, each followed by :func:`measured_with`."""
    line = measured_with(results)
    return "\n\n".join([table(results, reference), line, diagnosis_table(results), line])
