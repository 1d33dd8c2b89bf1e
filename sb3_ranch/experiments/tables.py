"""The comparison's Markdown tables, built from per-run records alone (the lines of ``results.csv``).

The report (:mod:`sb3_ranch.experiments.report`) and ``sb3-ranch tables`` (which rebuilds the docs'
tables from the committed summaries in ``results_record/``) print the same tables from the same records
with the same seeded statistics, so a table in the docs can be checked against its record exactly.

Per task: the paper's table layout (SR, the paper-term return, TCT, PL; our IQM over seeds [95 %
stratified bootstrap CI] with the Holm-adjusted rank-sum p against the reference row, beside the
paper's numbers), then the training reward's return, the failed episodes, collisions, sample efficiency
and smoothness. Then the tests table (U, raw and Holm p, probability of improvement) and the aggregate
over tasks (stratified IQM, the stratified rank-sum test, probability of improvement). The success and runs
tables are :mod:`sb3_ranch.experiments.run_tables`. Every table ends with the line
:func:`~sb3_ranch.experiments.run_tables.measured_with`: the hyperparameter file and optimizer of each row,
budget, seeds and commit.

``sb3-ranch tables`` prints every table of the summaries in ``results_record/`` (``<record>/<table>``, e.g.
``smoke/patrol``) or, with ``--write PAGE ...``, rewrites each region of a docs page marked
``<!-- table:<record>/<table> -->`` ... ``<!-- /table:<record>/<table> -->`` with its table
(:func:`rewrite_marked`); ``--check PAGE ...`` fails if a marked region differs from its rebuild.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.experiments import stats as st
from sb3_ranch.experiments.algorithms import REFERENCE_ROW
from sb3_ranch.experiments.paper import paper_value
from sb3_ranch.experiments.results import read_summary
from sb3_ranch.experiments.run_tables import (
    Record,
    curves_table,
    markdown_header,
    measured_with,
    runs_table,
    success_table,
)


@dataclass(frozen=True)
class Metric:
    """A column of the tables: result key, label, display scale and direction.

    :param paper_key: the key of the paper's number shown beside ours (``None``: the paper has none).
    """

    key: str
    label: str
    scale: float = 1.0
    higher_is_better: bool = True
    digits: int = 1
    paper_key: str | None = None


METRICS = (
    Metric("success_rate", "SR (%)", 100.0, paper_key="success_rate"),
    # the sum of the paper's reward terms (eqs. (8)-(10)), whatever reward the run was trained on
    Metric("paper_return", "Return, eqs. 8-10", paper_key="team_return"),
    Metric("completion_time", "TCT (s)", higher_is_better=False, digits=2, paper_key="completion_time"),
    Metric("path_length", "PL (m)", higher_is_better=False, paper_key="path_length"),
)
EXTRA_METRICS = (
    Metric("team_return", "Return, training reward"),
    Metric("failures", "Failed episodes per run", higher_is_better=False),
    Metric("path_length_failed", "PL of failed episodes (m)", higher_is_better=False),
    Metric("collisions", "Collisions", higher_is_better=False),
    # sample efficiency: first learning-curve evaluation with >= 80 % greedy success (nan: never reached)
    Metric("timesteps_to_80", "Timesteps to 80 % SR", higher_is_better=False, digits=0),
    # path smoothness (the paper's Figs. 4-6 argue smoother paths): heading change per metre travelled
    Metric("task/heading_change_per_m", "Heading change (rad/m)", higher_is_better=False, digits=3),
)


def scores(records: Sequence[Record], row: str, task: str, key: str) -> np.ndarray:
    """Per-run values of ``key`` for ``row`` on ``task`` (``nan`` where a record has none)."""
    chosen = [r.get(key, np.nan) for r in records if r["algorithm"] == row and r["task"] == task]
    return np.array([np.nan if v is None or v == "" else v for v in chosen], dtype=float)


def _reference_tests(
    records: Sequence[Record], rows: Sequence[str], task: str, metric: Metric, seed: int
) -> list[dict[str, Any]]:
    """The reference row against every other row on one task and metric, Holm-adjusted as a family."""
    reference = scores(records, REFERENCE_ROW, task, metric.key)
    sign = 1.0 if metric.higher_is_better else -1.0
    family = []
    for row in rows:
        if row == REFERENCE_ROW:
            continue
        other = scores(records, row, task, metric.key)
        test = st.ranksum_test(reference, other, seed=seed)
        poi = st.probability_of_improvement([sign * reference], [sign * other], seed=seed)
        family.append({"task": task, "row": row, "metric": metric.key, "test": test, "poi": poi})
    for entry, adjusted in zip(family, st.holm_adjust([e["test"].pvalue for e in family]), strict=True):
        entry["p_holm"] = float(adjusted)
    return family


def _aggregate(records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str], seed: int) -> dict:
    """Success rate over tasks: stratified IQM per row; against the reference row the stratified rank-sum
    test (Holm over the rows) and the probability of improvement."""
    per_task = {row: [scores(records, row, t, "success_rate") for t in tasks] for row in rows}
    iqm = {row: st.stratified_bootstrap_ci(per_task[row], seed=seed) for row in rows}
    if REFERENCE_ROW not in rows:
        return {"iqm": iqm, "tests": {}, "poi": {}, "p_holm": {}}
    others = [row for row in rows if row != REFERENCE_ROW]
    reference = per_task[REFERENCE_ROW]
    tests = {row: st.stratified_ranksum_test(reference, per_task[row], seed=seed) for row in others}
    poi = {row: st.probability_of_improvement(reference, per_task[row], seed=seed) for row in others}
    p_holm = dict(zip(others, st.holm_adjust([tests[row].pvalue for row in others]), strict=True))
    return {"iqm": iqm, "tests": tests, "poi": poi, "p_holm": p_holm}


def compute_statistics(
    records: Sequence[Record], rows: Sequence[str], tasks: Sequence[str], seed: int = 0
) -> dict[str, Any]:
    """IQM + CI per cell; per-task tests of the reference row against every other row; the aggregate.

    :return: ``{"cells": {(task, row, key): {"ci", "n", "p_holm"}}, "tests": [...], "aggregate": {...}}``
    """
    cells: dict[tuple[str, str, str], dict[str, Any]] = {}
    tests: list[dict[str, Any]] = []
    for task in tasks:
        for metric in METRICS + EXTRA_METRICS:
            for row in rows:
                values = scores(records, row, task, metric.key)
                interval = st.stratified_bootstrap_ci([values], seed=seed)
                cells[(task, row, metric.key)] = {"ci": interval, "n": int(np.isfinite(values).sum())}
            if REFERENCE_ROW in rows:
                family = _reference_tests(records, rows, task, metric, seed)
                for entry in family:
                    cells[(task, entry["row"], metric.key)]["p_holm"] = entry["p_holm"]
                tests.extend(family)
    return {"cells": cells, "tests": tests, "aggregate": _aggregate(records, rows, tasks, seed)}


def _fmt(value: float | None, digits: int = 1) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}f}"


def _fmt_p(p: float | None) -> str:
    if p is None or not math.isfinite(p):
        return ""
    stars = "**" if p < 0.01 else "*" if p < 0.05 else ""
    return f"p={p:.3f}{stars}" if p >= 0.001 else f"p<0.001{stars}"


def ci_text(interval: st.Interval, scale: float = 1.0, digits: int = 1) -> str:
    """``estimate [low, high]`` of an interval, scaled."""
    low, high = _fmt(interval.low * scale, digits), _fmt(interval.high * scale, digits)
    return f"{_fmt(interval.estimate * scale, digits)} [{low}, {high}]"


def _cell(cell: Mapping[str, Any], metric: Metric) -> str:
    ci = cell["ci"]
    if not math.isfinite(ci.estimate):
        return "–"
    text = ci_text(ci, metric.scale, metric.digits)
    p = _fmt_p(cell.get("p_holm"))
    return f"{text}<br>{p}" if p else text


def task_table(records: Sequence[Record], statistics: Mapping, rows: Sequence[str], task: str) -> list[str]:
    """The paper's layout on one task: ours (IQM [CI], Holm p) beside the paper's numbers."""
    labels = ["Algorithm"]
    for m in METRICS:
        labels += [f"{m.label} ours", f"{m.label} paper"] if m.paper_key else [m.label]
    lines = markdown_header(labels)
    for row in rows:
        cells = []
        for metric in METRICS:
            cells.append(_cell(statistics["cells"][(task, row, metric.key)], metric))
            if metric.paper_key:
                cells.append(_fmt(paper_value(metric.paper_key, row, task), metric.digits))
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return [*lines, "", measured_with(records, rows, [task])]


def extra_table(records: Sequence[Record], statistics: Mapping, rows: Sequence[str], task: str) -> list[str]:
    """Training-reward return, failed episodes, collisions, sample efficiency and smoothness (IQM [CI],
    Holm p, seeds with a value)."""
    lines = markdown_header(["Algorithm"] + [m.label for m in EXTRA_METRICS])
    for row in rows:
        cells = []
        for metric in EXTRA_METRICS:
            cell = statistics["cells"][(task, row, metric.key)]
            cells.append(f"{_cell(cell, metric)} (n={cell['n']})")
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return [*lines, "", measured_with(records, rows, [task])]


def tests_table(records: Sequence[Record], statistics: Mapping, rows: Sequence[str], tasks) -> list[str]:
    """Every per-task test of the reference row: U, exact (or Monte Carlo) p, Holm p, P(improvement)."""
    if not statistics["tests"]:
        return [f"(no {REFERENCE_ROW} row in this grid)"]
    lines = markdown_header(
        ["Task", f"{REFERENCE_ROW} vs", "Metric", "U", "p", "p method", "p (Holm)", "P(better) [95 % CI]"]
    )
    labels = {m.key: m.label for m in METRICS + EXTRA_METRICS}
    for e in statistics["tests"]:
        test, poi = e["test"], e["poi"]
        lines.append(
            f"| {e['task']} | {e['row']} | {labels[e['metric']]} | {_fmt(test.statistic)} | "
            f"{_fmt(test.pvalue, 3)} | {test.method} | {_fmt(e['p_holm'], 3)} | {ci_text(poi, digits=2)} |"
        )
    return [*lines, "", measured_with(records, rows, tasks)]


def aggregate_table(records: Sequence[Record], statistics: Mapping, rows: Sequence[str], tasks) -> list[str]:
    """Success rate over tasks: stratified IQM [CI], the stratified rank-sum test and P(improvement)."""
    aggregate = statistics["aggregate"]
    lines = markdown_header(
        [
            "Algorithm",
            "IQM SR % [95 % CI]",
            "stratified p",
            "p (Holm)",
            f"P({REFERENCE_ROW} better) [95 % CI]",
        ]
    )
    for row in rows:
        test, poi = aggregate["tests"].get(row), aggregate["poi"].get(row)
        p = "–" if test is None else f"{_fmt(test.pvalue, 3)} ({test.method})"
        p_holm = _fmt(aggregate["p_holm"].get(row), 3)
        poi_text = "–" if poi is None else ci_text(poi, digits=2)
        lines.append(f"| {row} | {ci_text(aggregate['iqm'][row], 100.0)} | {p} | {p_holm} | {poi_text} |")
    return [*lines, "", measured_with(records, rows, tasks)]


def all_tables(
    records: Sequence[Record], statistics: Mapping[str, Any], rows: Sequence[str], tasks: Sequence[str]
) -> dict[str, list[str]]:
    """Every table by name (``success``, ``success-excerpt``, ``<task>``, ``<task>-extra``, ``tests``,
    ``aggregate``, in report order, then ``runs`` and ``curves``, which the report does not print).

    :param records: per-run records
    :param statistics: :func:`compute_statistics` of the records
    :param rows: rows in table order
    :param tasks: tasks in table order
    """
    tables: dict[str, list[str]] = {"success": success_table(records, rows, tasks)}
    # the same rows without the provenance line, for a page that names the record instead (the README)
    tables["success-excerpt"] = tables["success"][: len(rows) + 2]
    for task in tasks:
        tables[task] = task_table(records, statistics, rows, task)
        tables[f"{task}-extra"] = extra_table(records, statistics, rows, task)
    tables["tests"] = tests_table(records, statistics, rows, tasks)
    tables["aggregate"] = aggregate_table(records, statistics, rows, tasks)
    # one line per run with its task metrics and curve: a grid of a few single-seed study runs
    tables["runs"] = runs_table(records, rows, tasks)
    tables["curves"] = curves_table(records, rows, tasks)
    return tables


#: a docs region a table is written into: ``<!-- table:<record>/<table> -->`` ... ``<!-- /table:... -->``
MARKED_REGION = re.compile(
    r"(<!-- table:(?P<name>[\w.-]+/[\w.-]+) -->\n).*?(<!-- /table:(?P=name) -->)", re.S
)


def summary_tables(summary: Mapping[str, Any]) -> dict[str, str]:
    """Every table of a ``summary.json`` (:func:`sb3_ranch.experiments.results.read_summary`) as Markdown,
    exactly as its report printed it.

    :param summary: the parsed summary
    """
    records, rows, tasks = summary["records"], summary["rows"], summary["tasks"]
    statistics = compute_statistics(records, rows, tasks)
    return {name: "\n".join(lines) for name, lines in all_tables(records, statistics, rows, tasks).items()}


def record_tables(folder: str | Path) -> dict[str, str]:
    """The tables of every ``<name>.json`` summary in a results record folder, as ``<name>/<table>``.

    :param folder: e.g. ``results_record/``
    :raises FileNotFoundError: if the folder holds no summary
    """
    paths = sorted(Path(folder).glob("*.json"))
    if not paths:
        raise FileNotFoundError(f"no summary .json files in {folder}")
    return {
        f"{path.stem}/{name}": text
        for path in paths
        for name, text in summary_tables(read_summary(path)).items()
    }


def rewrite_marked(text: str, tables: Mapping[str, str]) -> tuple[str, list[str]]:
    """``text`` with every marked region's content replaced by its table; the names it rewrote.

    :param text: a Markdown page
    :param tables: table name -> Markdown (:func:`record_tables`)
    :raises ValueError: naming a marked table that is not in ``tables``
    """
    unknown = [m["name"] for m in MARKED_REGION.finditer(text) if m["name"] not in tables]
    if unknown:
        raise ValueError(f"marked tables without a record: {unknown} (known: {sorted(tables)})")
    names = [m["name"] for m in MARKED_REGION.finditer(text)]
    rewritten = MARKED_REGION.sub(lambda m: f"{m[1]}{tables[m['name']]}\n{m[3]}", text)
    return rewritten, names
