"""The comparison report: ``report.md`` with tables, statistics and figures, plus raw per-seed CSV/JSON.

``write_report(out)`` reads the ``out/runs/<task>/<row>/seed_<s>/result.json`` of the folder's preset grid
(:mod:`sb3_ranch.experiments.results`) and writes, into ``out``:

- ``report.md``: per task, the paper's table layout (rows algorithms, columns SR / reward / TCT / PL) with
  our IQM over seeds, its 95 % stratified bootstrap CI and the Holm-adjusted rank-sum p-value against
  IDDQN, beside the paper's own numbers; then the statistics table (U, raw and adjusted p, probability of
  improvement), the aggregate over tasks, the timing, the target network's tau over the runs
  (:mod:`sb3_ranch.experiments.target_schedule`), the figures and the notes on interpretation;
- ``results.csv`` / ``results.json``: one record per run (row, task, seed, metrics; JSON adds episodes
  and the learning curve);
- ``figures/*.png``: reward curves, SR bars, PL + TCT bars, trajectories per task
  (:mod:`sb3_ranch.experiments.figures`).

The unit of the statistics is a run (seed): each run's metric is its mean over its evaluation episodes.
Holm's correction is applied per task and metric over the comparisons of IDDQN with every other row.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.experiments import stats as st
from sb3_ranch.experiments.algorithms import ALGORITHMS, REFERENCE_ROW
from sb3_ranch.experiments.figures import write_figures
from sb3_ranch.experiments.paper import paper_value
from sb3_ranch.experiments.results import load_results, read_preset, write_raw
from sb3_ranch.experiments.target_schedule import schedule_lines
from sb3_ranch.tasks import TASKS


@dataclass(frozen=True)
class Metric:
    """A column of the table: result key, label, display scale and direction."""

    key: str
    label: str
    scale: float = 1.0
    higher_is_better: bool = True
    digits: int = 1


METRICS = (
    Metric("success_rate", "SR (%)", 100.0),
    Metric("team_return", "Reward", 1.0),
    Metric("completion_time", "TCT (s)", 1.0, higher_is_better=False, digits=2),
    Metric("path_length", "PL (m)", 1.0, higher_is_better=False),
)
EXTRA_METRICS = (
    Metric("collisions", "Collisions", 1.0, higher_is_better=False),
    # sample efficiency: first learning-curve evaluation with >= 80 % greedy success (nan: never reached)
    Metric("timesteps_to_80", "Timesteps to 80 % SR", 1.0, higher_is_better=False, digits=0),
    # path smoothness (the paper's Figs. 4-6 argue smoother paths): heading change per metre travelled
    Metric("task/heading_change_per_m", "Heading change (rad/m)", 1.0, higher_is_better=False, digits=3),
)


def _order(values: Sequence[str], preferred: Sequence[str]) -> list[str]:
    unique = list(dict.fromkeys(values))
    return sorted(unique, key=lambda v: (preferred.index(v) if v in preferred else len(preferred), v))


def _scores(records: Sequence[Mapping[str, Any]], row: str, task: str, key: str) -> np.ndarray:
    # results written before a metric existed have no value for it: nan, left out of the statistics
    chosen = [r.get(key, np.nan) for r in records if r["algorithm"] == row and r["task"] == task]
    return np.array([np.nan if v is None or v == "" else v for v in chosen], dtype=float)


def compute_statistics(
    records: Sequence[Mapping[str, Any]], rows: Sequence[str], tasks: Sequence[str], seed: int = 0
) -> dict[str, Any]:
    """IQM + CI per cell; rank-sum, Holm and P(improvement) of the reference row against every other row."""
    cells: dict[tuple[str, str, str], dict[str, Any]] = {}
    tests: list[dict[str, Any]] = []
    others = [row for row in rows if row != REFERENCE_ROW]
    for task in tasks:
        for metric in METRICS + EXTRA_METRICS:
            for row in rows:
                scores = _scores(records, row, task, metric.key)
                interval = st.stratified_bootstrap_ci([scores], seed=seed)
                cells[(task, row, metric.key)] = {"ci": interval, "n": int(np.isfinite(scores).sum())}
            if REFERENCE_ROW not in rows:
                continue
            family = []
            reference = _scores(records, REFERENCE_ROW, task, metric.key)
            sign = 1.0 if metric.higher_is_better else -1.0
            for row in others:
                other = _scores(records, row, task, metric.key)
                test = st.ranksum_test(reference, other)
                poi = st.probability_of_improvement([sign * reference], [sign * other], seed=seed)
                family.append({"task": task, "row": row, "metric": metric.key, "test": test, "poi": poi})
            for entry, adjusted in zip(
                family, st.holm_adjust([e["test"].pvalue for e in family]), strict=True
            ):
                entry["p_holm"] = float(adjusted)
                cells[(task, entry["row"], metric.key)]["p_holm"] = float(adjusted)
            tests.extend(family)
    aggregate = {
        row: st.stratified_bootstrap_ci([_scores(records, row, t, "success_rate") for t in tasks], seed=seed)
        for row in rows
    }
    aggregate_poi = {
        row: st.probability_of_improvement(
            [_scores(records, REFERENCE_ROW, t, "success_rate") for t in tasks],
            [_scores(records, row, t, "success_rate") for t in tasks],
            seed=seed,
        )
        for row in others
        if REFERENCE_ROW in rows
    }
    return {"cells": cells, "tests": tests, "aggregate": aggregate, "aggregate_poi": aggregate_poi}


def _fmt(value: float | None, digits: int = 1) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}f}"


def _fmt_p(p: float | None) -> str:
    if p is None or not math.isfinite(p):
        return ""
    stars = "**" if p < 0.01 else "*" if p < 0.05 else ""
    return f"p={p:.3f}{stars}" if p >= 0.001 else f"p<0.001{stars}"


def _ci_text(interval: st.Interval, scale: float = 1.0, digits: int = 1) -> str:
    low, high = _fmt(interval.low * scale, digits), _fmt(interval.high * scale, digits)
    return f"{_fmt(interval.estimate * scale, digits)} [{low}, {high}]"


def _cell(cell: Mapping[str, Any], metric: Metric) -> str:
    ci, s = cell["ci"], metric.scale
    if not math.isfinite(ci.estimate):
        return "–"
    text = _ci_text(ci, s, metric.digits)
    p = _fmt_p(cell.get("p_holm"))
    return f"{text}<br>{p}" if p else text


def _task_table(task: str, rows: Sequence[str], statistics: Mapping[str, Any]) -> list[str]:
    header = ["Algorithm"] + [f"{m.label} {who}" for m in METRICS for who in ("ours", "paper")]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        cells = []
        for metric in METRICS:
            cells.append(_cell(statistics["cells"][(task, row, metric.key)], metric))
            cells.append(_fmt(paper_value(metric.key, row, task), metric.digits))
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return lines


def _extra_table(task: str, rows: Sequence[str], statistics: Mapping[str, Any]) -> list[str]:
    """Collisions, sample efficiency and path smoothness of every row (IQM [CI], seeds with a value)."""
    header = ["Algorithm"] + [m.label for m in EXTRA_METRICS]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        cells = []
        for metric in EXTRA_METRICS:
            cell = statistics["cells"][(task, row, metric.key)]
            cells.append(f"{_cell(cell, metric)} (n={cell['n']})")
        lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return lines


def _tests_table(statistics: Mapping[str, Any]) -> list[str]:
    lines = [
        f"| Task | {REFERENCE_ROW} vs | Metric | U | p | p (Holm) | P({REFERENCE_ROW} better) [95 % CI] |",
        "|---|---|---|---|---|---|---|",
    ]
    labels = {m.key: m.label for m in METRICS + EXTRA_METRICS}
    for e in statistics["tests"]:
        test, poi = e["test"], e["poi"]
        lines.append(
            f"| {e['task']} | {e['row']} | {labels[e['metric']]} | {_fmt(test.statistic)} | "
            f"{_fmt(test.pvalue, 3)} | {_fmt(e['p_holm'], 3)} | {_ci_text(poi, digits=2)} |"
        )
    return lines


def _setup_lines(results: Sequence[Mapping[str, Any]], out: Path, rows, tasks) -> list[str]:
    preset = read_preset(out)
    seeds = sorted({r["spec"]["seed"] for r in results})
    specs = [r["spec"] for r in results]
    timesteps = sorted({s["n_timesteps"] for s in specs if not ALGORITHMS[s["algorithm"]].is_heuristic})
    episodes = sorted({s["eval_episodes"] for s in specs})
    train_hours = sum(r["timing"]["train_seconds"] + r["timing"]["eval_seconds"] for r in results) / 3600
    env_kwargs = {
        row: sorted(
            {json.dumps(r["env_kwargs"], sort_keys=True) for r in results if r["spec"]["algorithm"] == row}
        )
        for row in rows
    }
    env_kwargs_text = "; ".join(f"{row} {', '.join(kwargs)}" for row, kwargs in env_kwargs.items())
    commits = sorted({str(r.get("versions", {}).get("commit")) for r in results})
    lines = [
        f"- preset: **{preset.get('name', 'custom')}**"
        + (f" — {preset['description']}" if preset.get("description") else ""),
        f"- grid: {len(rows)} rows x {len(tasks)} tasks x {len(seeds)} seeds {seeds} = {len(results)} runs",
        f"- training budget per run: {', '.join(f'{t:,}' for t in timesteps)} SB3 timesteps (robot "
        f"transitions); greedy evaluation episodes per run: {', '.join(map(str, episodes))}",
        f"- env kwargs per row (the rest are the env defaults): {env_kwargs_text}",
        f"- code: sb3_ranch commit {', '.join(commits)} (`None`: not recorded or not a git checkout)",
        f"- run time: {train_hours:.2f} h summed over runs (training + evaluation, wall clock)",
        f"- generated {datetime.now(UTC).strftime('%Y-%m-%d %H:%M UTC')} from `{out}`",
    ]
    return lines


NOTES = """- **Ours** = interquartile mean (IQM) over seeds of each run's mean over its greedy evaluation
  episodes, with its 95 % stratified bootstrap CI in brackets (Agarwal et al. 2021; 2000 resamples, seeded).
  With fewer than 4 seeds the IQM equals the mean.
- **p** = two-sided Wilcoxon rank-sum test (computed as Mann-Whitney U, `scipy.stats.mannwhitneyu`: exact
  without ties for small samples, tie-corrected normal approximation otherwise) of IDDQN against that row
  over seeds, Holm-adjusted per task and metric over the comparisons with IDDQN; `*` p < 0.05,
  `**` p < 0.01 (the paper's thresholds). With n seeds per row the smallest possible p is 2 / C(2n, n)
  (0.333 for 2 seeds, 0.1 for 3, 0.0079 for 5), before Holm.
- **TCT** averages the completion time of *successful* episodes only (– when a row never succeeded);
  **PL** is the mean over robots of each robot's path length in metres, over all evaluation episodes;
  **Reward** is the team return: the sum over robots of each robot's episode return under *our* reward
  functions (eqs. 8-10 as implemented in `sb3_ranch.envs`), so its scale is not the paper's.
- **Timesteps to 80 % SR** (sample efficiency): the first learning-curve evaluation whose greedy success
  rate reaches 80 %, IQM over the seeds that reached it (n = how many did); needs `eval_freq` > 0.
  **Heading change** (path smoothness): the team's summed absolute change of heading per metre travelled
  (rad/m; robots slower than 0.1 m/s have no heading), lower is smoother.
- **Paper** = the numbers in the paper's text (its figures are not read); – = not reported. The paper gives
  no seeds, spread or episode counts.
- **MATD3** here is SB3 TD3 with one actor and twin critics shared by all robots (parameter sharing, each
  network sees one robot's observation), not MATD3 with centralised critics. MADDQN = our `DDQN`, MADQN =
  SB3 `DQN`, both with parameter sharing.
"""


def _timing_lines(records: Sequence[Mapping[str, Any]], rows: Sequence[str]) -> list[str]:
    lines = [
        "## Timing per run",
        "",
        "| Algorithm | runs | timesteps | train s (wall) | CPU s | timesteps / CPU s |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        mine = [r for r in records if r["algorithm"] == row]
        cpu = float(np.mean([r["cpu_seconds"] for r in mine]))
        steps = float(np.mean([r["n_timesteps"] for r in mine]))
        train = float(np.mean([r["train_seconds"] for r in mine]))
        if ALGORITHMS[row].is_heuristic:  # nothing trained: no budget, no rate
            lines.append(f"| {row} | {len(mine)} | – | {train:.1f} | {cpu:.1f} | – |")
            continue
        rate = f"{steps / max(cpu, 1e-9):,.0f}"
        lines.append(f"| {row} | {len(mine)} | {steps:,.0f} | {train:.1f} | {cpu:.1f} | {rate} |")
    return lines


def write_report(out: str | Path) -> Path:
    """Write ``report.md``, ``results.csv``, ``results.json`` and ``figures/`` into ``out``.

    :return: the path of ``report.md``.

    :raises ValueError: when ``out`` holds no run results.
    """
    out = Path(out)
    results, ignored = load_results(out)
    if not results:
        raise ValueError(f"no run results under {out / 'runs'}: run `sb3-ranch compare` first")
    records = write_raw(results, out)
    rows = _order([r["algorithm"] for r in records], [*read_preset(out).get("algorithms", []), *ALGORITHMS])
    tasks = _order([r["task"] for r in records], list(TASKS))
    statistics = compute_statistics(records, rows, tasks)
    figures = write_figures(results, statistics, rows, tasks, out)
    lines = ["# sb3-ranch comparison", "", *_setup_lines(results, out, rows, tasks)]
    if ignored:
        lines.append(f"- {ignored} result file(s) under `runs/` are not in this preset's grid: left out")
    lines.append("")
    lines += ["## Results beside the paper", ""]
    for task in tasks:
        lines += [f"### {task}", "", *_task_table(task, rows, statistics), ""]
        lines += [
            "Collisions, sample efficiency and path smoothness:",
            "",
            *_extra_table(task, rows, statistics),
            "",
        ]
    lines += ["Reading the tables:", "", NOTES, "## Statistics: IDDQN against each row", ""]
    lines += [*_tests_table(statistics), ""] if statistics["tests"] else ["(no IDDQN row in this grid)", ""]
    lines += [
        "## Aggregate over tasks (success rate)",
        "",
        "| Algorithm | IQM SR % [95 % CI] | P(IDDQN better) [95 % CI] |",
        "|---|---|---|",
    ]
    for row in rows:
        agg, poi = statistics["aggregate"][row], statistics["aggregate_poi"].get(row)
        poi_text = "–" if poi is None else _ci_text(poi, digits=2)
        lines.append(f"| {row} | {_ci_text(agg, 100.0)} | {poi_text} |")
    lines += ["", *_timing_lines(records, rows)]
    lines += ["", *schedule_lines(out, results, rows, tasks)]
    lines += ["", "## Figures", ""]
    lines += [f"![{name}]({path.relative_to(out).as_posix()})" + "\n" for name, path in figures.items()]
    lines += [
        "",
        "## Raw results",
        "",
        "Per-seed metrics: [`results.csv`](results.csv), with episodes and learning curves: "
        "[`results.json`](results.json); each run's own record: `runs/<task>/<row>/seed_<s>/result.json`.",
    ]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report
