"""Per-run tables of the results record, built from the runs' records alone, and the provenance line that
ends every table (:func:`measured_with`).

- the success table: greedy success per seed and its mean, per row and task (the report opens with it);
- the runs table, for a grid of a few single-seed study runs (not in the report): one line per run with its
  success, ``distinct_targets``, the task's own metrics and the learning curve's success points;
- the curves table (not in the report, which plots them): the mean greedy learning curve per row and task.

The statistical tables (IQM, tests, aggregate) are :mod:`sb3_ranch.experiments.tables`, which also builds
these into ``sb3-ranch tables``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

#: a run's record: row (``algorithm``), task, seed, budget, provenance and its summary metrics
Record = Mapping[str, Any]


def markdown_header(labels: Sequence[str]) -> list[str]:
    """A Markdown table's header line and its separator."""
    return ["| " + " | ".join(labels) + " |", "|" + "---|" * len(labels)]


def _optimizers(records: Sequence[Record], row: str) -> str:
    mine = [r for r in records if r["algorithm"] == row]
    if not mine:
        return f"{row} not run"
    if not any(r.get("hparams_file") for r in mine):
        return f"{row} scripted (nothing trained)"
    files = sorted({str(r.get("hparams_file")) for r in mine})
    optimizers = sorted({str(r.get("optimizer")) for r in mine})
    # a run recorded under a row name whose mechanisms have since changed names what it ran
    mechanisms = sorted({str(r["mechanisms"]) for r in mine if r.get("mechanisms")})
    ran = f", {'; '.join(mechanisms)}" if mechanisms else ""
    return f"{row} `{'`, `'.join(files)}` with {', '.join(optimizers)}{ran}"


def measured_with(records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str]) -> str:
    """One line: each row's hyperparameter file and optimizer, the budgets, seeds, episodes and commit."""
    chosen = [r for r in records if r["task"] in tasks]
    learners = [r for r in chosen if r.get("hparams_file")]
    budgets = sorted({int(r["n_timesteps"]) for r in learners})
    seeds = sorted({int(r["seed"]) for r in chosen})
    episodes = sorted({int(r["eval_episodes"]) for r in chosen})
    commits = sorted({str(r.get("commit")) for r in chosen})
    return (
        f"Measured with: {'; '.join(_optimizers(chosen, row) for row in rows)}; "
        f"{', '.join(f'{b:,}' for b in budgets) or '–'} timesteps per learner run, seeds {seeds}, "
        f"{', '.join(map(str, episodes))} greedy evaluation episodes per run; commit {', '.join(commits)}."
    )


def _percent(value: float) -> str:
    """A success rate in percent, with one decimal only where it is not whole (``87.5``, ``92``)."""
    return f"{100.0 * value:.1f}".removesuffix(".0")


def runs_of(records: Sequence[Record], row: str, task: str) -> list[Record]:
    """The records of ``row`` on ``task``, seeds in increasing order."""
    mine = (r for r in records if r["algorithm"] == row and r["task"] == task)
    return sorted(mine, key=lambda r: r["seed"])


def success_table(records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str]) -> list[str]:
    """Greedy success per seed, then the mean over seeds, per row and task (``40 / 50: 45 %``, seeds in
    increasing order; ``–`` where a row did not run a task): the raw numbers behind the IQM columns."""
    lines = markdown_header(["Algorithm", *tasks])
    for row in rows:
        cells = []
        for task in tasks:
            values = [r["success_rate"] for r in runs_of(records, row, task)]
            per_seed = " / ".join(_percent(v) for v in values)
            cells.append(f"{per_seed}: {_percent(float(np.mean(values)))} %" if values else "–")
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return [*lines, "", measured_with(records, rows, tasks)]


def _mean_text(value: float) -> str:
    """A mean over episodes with at most two decimals (``5.55``, ``1.8``, ``2``)."""
    return f"{value:.2f}".rstrip("0").rstrip(".")


def _finite(record: Record, key: str) -> float | None:
    value = record.get(key)
    return float(value) if isinstance(value, int | float) and math.isfinite(value) else None


#: task metrics the runs table reads as a count out of a total: (key, total key, noun); patrol's total
#: is its waypoints, ``waypoints_visited / coverage`` (coverage is the visited share)
_COUNTS = (
    ("task/waypoints_visited", None, "waypoints"),
    ("task/predators_detected", "task/predators_total", "predators"),
    ("task/runaways_turned", "task/runaways_total", "runaways turned"),
)
#: task metrics it reads as a mean (``0.45 escaped``) or a share in percent (``73 % of the herd in the pen``)
_MEANS = (("task/animals_escaped", "escaped"),)
_SHARES = (
    ("task/predator_reached_herd", "predator reached the herd"),
    ("task/herd_in_pen_fraction", "of the herd in the pen"),
)
#: task keys that are not the task's own outcome: a column of their own, the extra table, or a total above
_NOT_OUTCOMES = {
    "task/distinct_targets",
    "task/heading_to_targets",
    "task/heading_change_per_m",
    "task/coverage",
    "task/predators_total",
    "task/runaways_total",
}


def task_metrics_text(record: Record) -> str:
    """The task's own metrics of one run, compact (``5.55 / 6 waypoints, 1.8 / 2 predators``; means over
    the evaluation episodes), any other ``task/`` metric as ``name value``; ``–`` if it has none."""
    parts = []
    for key, total_key, noun in _COUNTS:
        value = _finite(record, key)
        if value is None:
            continue
        if total_key is None:  # waypoints: the total from the visited share
            coverage = _finite(record, "task/coverage")
            total = round(value / coverage) if coverage else None
        else:
            total = _finite(record, total_key)
        parts.append(
            f"{_mean_text(value)} / {_mean_text(total)} {noun}" if total else f"{_mean_text(value)} {noun}"
        )
    parts += [f"{_mean_text(v)} {noun}" for key, noun in _MEANS if (v := _finite(record, key)) is not None]
    parts += [f"{100 * v:.0f} % {noun}" for key, noun in _SHARES if (v := _finite(record, key)) is not None]
    known = {key for key, *_ in _COUNTS + _MEANS + _SHARES} | _NOT_OUTCOMES
    for key in sorted(k for k in record if k.startswith("task/") and k not in known):
        value = _finite(record, key)
        if value is not None:
            parts.append(f"{key.removeprefix('task/')} {value:.3g}")
    return ", ".join(parts) or "–"


def _steps_text(timesteps: float) -> str:
    """A curve point's timesteps, to the thousand: ``0``, ``50k``, ``1.25M``."""
    value = round(float(timesteps), -3)
    if value >= 1_000_000:
        return f"{value / 1_000_000:g}M"
    return f"{value / 1000:g}k" if value >= 1000 else f"{float(timesteps):g}"


def _grid_text(curve: Sequence[Mapping[str, Any]]) -> str:
    """A curve's evaluation points, ``0, 50k, ..., 300k`` (every point when there are at most three)."""
    labels = [_steps_text(point["timesteps"]) for point in curve]
    return ", ".join(labels if len(labels) <= 3 else [labels[0], labels[1], "...", labels[-1]])


def _curve_text(curve: Sequence[Mapping[str, Any]]) -> str:
    """A learning curve's greedy success points in whole percent, ``0, 33, 67 %``; ``–`` without points."""
    values = [point.get("success_rate") for point in curve]
    shown = ["–" if v is None or not math.isfinite(v) else f"{100 * v:.0f}" for v in values]
    return f"{', '.join(shown)} %" if shown else "–"


def runs_table(records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str]) -> list[str]:
    """One line per run (task, row, seed; tasks and rows in table order, seeds increasing), for a grid of
    a few single-seed runs: greedy success, ``distinct_targets`` (when the records have it), the task's own
    metrics (:func:`task_metrics_text`) and the learning curve's success points (header: their timesteps,
    when every run shares them; else each cell names its own). A timesteps column only when budgets differ.
    """
    chosen = [r for task in tasks for row in rows for r in runs_of(records, row, task)]
    distinct = any(_finite(r, "task/distinct_targets") is not None for r in chosen)
    outcomes = any(task_metrics_text(r) != "–" for r in chosen)
    budgets = len({int(r["n_timesteps"]) for r in chosen}) > 1
    grids = {_grid_text(r.get("curve") or []) for r in chosen}
    shared_grid = next(iter(grids)) if len(grids) == 1 and "" not in grids else None
    labels = ["Task", "Algorithm", "Seed", *(["Timesteps"] if budgets else []), "SR"]
    labels += ["`distinct_targets`"] if distinct else []
    labels += ["Task metrics (mean per episode)"] if outcomes else []
    labels.append(f"Curve: SR at {shared_grid}" if shared_grid else "Curve: SR")
    lines = markdown_header(labels)
    for r in chosen:
        curve = r.get("curve") or []
        cells = [r["task"], r["algorithm"], str(r["seed"])]
        cells += [f"{int(r['n_timesteps']):,}"] if budgets else []
        cells.append(f"{_percent(r['success_rate'])} %")
        if distinct:
            value = _finite(r, "task/distinct_targets")
            cells.append("–" if value is None else f"{value:.2f}")
        cells += [task_metrics_text(r)] if outcomes else []
        text = _curve_text(curve)
        cells.append(text if shared_grid or not curve else f"{text} at {_grid_text(curve)}")
        lines.append("| " + " | ".join(cells) + " |")
    return [*lines, "", measured_with(records, rows, tasks)]


def curves_table(records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str]) -> list[str]:
    """Mean greedy learning curves: one line per task and row, the mean success over its seeds at each
    curve point (columns: every point any run has, to the thousand timesteps; ``–`` where no run of the
    line has that point), the number of seeds in the line.
    """
    chosen = [r for task in tasks for row in rows for r in runs_of(records, row, task) if r.get("curve")]
    points = sorted({round(float(p["timesteps"]), -3) for r in chosen for p in r["curve"]})
    lines = markdown_header(["Task", "Algorithm", "Seeds", *(_steps_text(p) for p in points)])
    for task in tasks:
        for row in rows:
            mine = [r for r in runs_of(records, row, task) if r.get("curve")]
            if not mine:
                continue
            cells = [task, row, str(len(mine))]
            for point in points:
                values = [
                    p["success_rate"]
                    for r in mine
                    for p in r["curve"]
                    if round(float(p["timesteps"]), -3) == point
                    and math.isfinite(p.get("success_rate", math.nan))
                ]
                cells.append(f"{100 * float(np.mean(values)):.0f}" if values else "–")
            lines.append("| " + " | ".join(cells) + " |")
    episodes = sorted({int(r["curve_episodes"]) for r in chosen if r.get("curve_episodes") is not None})
    of = f" of {', '.join(map(str, episodes))} episodes" if episodes else ""  # records before the field: none
    note = f"Mean greedy success (%) over the seeds at each learning-curve evaluation{of}."
    return [*lines, "", f"{note} {measured_with(records, rows, tasks)}"]
