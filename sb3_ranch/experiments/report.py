"""The comparison report: ``report.md`` with tables, statistics and figures, plus raw per-seed CSV/JSON.

``write_report(out)`` reads the ``out/runs/<task>/<row>/seed_<s>/result.json`` of the folder's preset grid
(:mod:`sb3_ranch.experiments.results`) and writes, into ``out``:

- ``report.md``: the tables of :mod:`sb3_ranch.experiments.tables` (per task the paper's layout beside
  the paper's numbers, the extra metrics, the tests, the aggregate over tasks), the timing, the target
  network's tau over the runs (:mod:`sb3_ranch.experiments.target_schedule`), the figures and the notes
  on interpretation;
- ``results.csv`` / ``results.json`` / ``summary.json`` / ``marl_eval.json``: the per-run records
  (:mod:`sb3_ranch.experiments.results`; ``summary.json`` is what ``results_record/`` keeps);
- ``figures/*.png``: reward curves, SR bars, PL + TCT bars, trajectories per task
  (:mod:`sb3_ranch.experiments.report_figures`).

The unit of the statistics is a run (seed): each run's metric is its mean over its evaluation episodes.
Holm's correction is applied per task and metric over the comparisons of IDDQN with every other row.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.experiments.algorithms import ALGORITHMS, REFERENCE_ROW
from sb3_ranch.experiments.report_figures import write_figures
from sb3_ranch.experiments.results import load_results, read_preset, write_raw, write_summary
from sb3_ranch.experiments.tables import all_tables, compute_statistics
from sb3_ranch.experiments.target_schedule import schedule_lines
from sb3_ranch.tasks import TASKS


def _order(values: Sequence[str], preferred: Sequence[str]) -> list[str]:
    unique = list(dict.fromkeys(values))
    return sorted(unique, key=lambda v: (preferred.index(v) if v in preferred else len(preferred), v))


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
- **p** = two-sided Wilcoxon rank-sum test of IDDQN against that row over seeds, its p from the exact
  permutation distribution of the rank sum (midranks for ties; Monte Carlo from a seeded generator only
  above 200,000 splits, marked `monte-carlo`), Holm-adjusted per task and metric over the comparisons with
  IDDQN; `*` p < 0.05, `**` p < 0.01 (the paper's thresholds). With n seeds per row no p is below
  2 / C(2n, n) (0.333 for 2 seeds, 0.1 for 3, 0.0079 for 5), before Holm.
- **Aggregate**: success rate over tasks; IQM of the pooled runs with a bootstrap resampling runs within
  each task; **stratified p** = van Elteren's stratified rank-sum test (ranks within each task, labels
  permuted within each task, exact), Holm-adjusted over the rows. Runs of different tasks are never
  ranked against each other.
- **TCT** and **PL** average the *successful* episodes only (– when a row never succeeded): how a success
  was reached, not how often. PL is the mean over robots of each robot's path length in metres. The failed
  episodes are counted apart (**Failed episodes per run**) with their own mean path length.
- **Return, eqs. 8-10** sums the paper's reward terms over the robots and the episode (eqs. 8-10 as
  implemented in `sb3_ranch.envs`, `reward_mode="paper"`), whatever reward the run was trained on: a
  shaped-reward run's evaluation episodes are replayed action for action on the paper's reward. Its scale
  is not the paper's. **Return, training reward** sums the reward the run was trained on (the env's
  `reward_mode`; the tuned files use the shaped reward, patrol's with the difference-reward potential).
- **Timesteps to 80 % SR** (sample efficiency): the first learning-curve evaluation whose greedy success
  rate reaches 80 %, IQM over the seeds that reached it (n = how many did), in robot transitions for every
  row (a joint-transition row's timesteps times its robots); needs `eval_freq` > 0.
  **Heading change** (path smoothness): the team's summed absolute change of heading per metre travelled
  (rad/m; robots slower than 0.1 m/s have no heading), lower is smoother.
- **Measured with** (under each table): each row's hyperparameter file and optimizer (from the runs'
  resolved hyperparameters), the budget, seeds, episodes and the code's commit.
- **Paper** = the numbers in the paper's text (its figures are not read); – = not reported. The paper gives
  no seeds, spread or episode counts.
- **ISTD3** is SB3 TD3 with one actor and twin critics shared by all robots (parameter sharing, each
  network sees one robot's observation); **MATD3** is TD3 with centralised critics that see every robot's
  observation and action (Ackermann et al. 2019). MADDQN = our `DDQN`, MADQN =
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
    """Write ``report.md``, ``results.csv``, ``results.json``, ``summary.json``, ``marl_eval.json`` and
    ``figures/`` into ``out``.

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
    tables = all_tables(records, statistics, rows, tasks)
    write_summary(out, records, results, rows, tasks)
    figures = write_figures(results, statistics, rows, tasks, out)
    lines = ["# sb3-ranch comparison", "", *_setup_lines(results, out, rows, tasks)]
    if ignored:
        lines.append(f"- {ignored} result file(s) under `runs/` are not in this preset's grid: left out")
    lines += ["", "## Success per seed (greedy evaluation)", "", *tables["success"]]
    lines += ["", "## Results beside the paper", ""]
    for task in tasks:
        lines += [f"### {task}", "", *tables[task], ""]
        lines += ["Training reward, failed episodes, collisions, sample efficiency and path smoothness:", ""]
        lines += [*tables[f"{task}-extra"], ""]
    lines += ["Reading the tables:", "", NOTES, f"## Statistics: {REFERENCE_ROW} against each row", ""]
    lines += [*tables["tests"], "", "## Aggregate over tasks (success rate)", "", *tables["aggregate"]]
    lines += ["", *_timing_lines(records, rows)]
    lines += ["", *schedule_lines(out, results, rows, tasks)]
    lines += ["", "## Figures", ""]
    lines += [f"![{name}]({path.relative_to(out).as_posix()})" + "\n" for name, path in figures.items()]
    lines += [
        "",
        "## Raw results",
        "",
        "Per-seed metrics: [`results.csv`](results.csv), with episodes and learning curves: "
        "[`results.json`](results.json); the compact summary the tables rebuild from "
        "(`sb3-ranch tables`): [`summary.json`](summary.json); for marl-eval / rliable: "
        "[`marl_eval.json`](marl_eval.json); each run's own record: "
        "`runs/<task>/<row>/seed_<s>/result.json`.",
    ]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report
