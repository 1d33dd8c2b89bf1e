"""The hint ladder measured: how much of each task the env's hints carry, and how much the learners learn
without them.

    sb3-ranch compare --preset studies/ladder_local.yml --out results/ladder_local --jobs 2
    sb3-ranch compare --preset studies/ladder_none.yml --out results/ladder_none --jobs 2
    python studies/coordination_ladder.py --level local=results/ladder_local \
        --level none=results/ladder_none --figure ladder.png --json ladder.json
    python studies/coordination_ladder.py --from-json results_record/studies/ladder.json  # tables only
    python studies/coordination_ladder.py --from-json results_record/studies/ladder.json \
        --level "none, team reward=results/ladder_none_team_reward" --json ladder.json  # add a level

Each ``compare`` grid trains the learners (MADDQN, IDDQN: the shipped files' settings, only the level
changed) on 5 seeds per task; the ``none`` grid also plays the scripted rows that read the same
observation (``Greedy``: every robot to its nearest open target; ``Claim``: a decentralised coordination
rule) and the true-state ``Heuristic``, on the same held-out episodes. This script adds the ``Follower``,
which steers along the hint of the hinted levels (``direction``; herding ``target``, as its file), plays it
on the same episodes, and prints one Markdown table per task: mean greedy success over the seeds with the
per-seed values, ``distinct_targets``, each learner's lead over ``Greedy`` and the exact two-sided rank-sum
p value of that difference (5 seeds against Greedy's 5 evaluation sets; 0.0079 is the smallest p value 5 vs
5 can give), then IDDQN against MADDQN at every level both ran (exact rank-sum p per task, exact stratified
van Elteren p over the tasks). A grid may also be an ablation under its own label, e.g.
``--level "local, no share=results/ladder_local_no_share"`` (``studies/ladder_local_no_share.yml``).
With ``--from-json`` the ``--level`` grids add levels to the recorded ladder (a recorded level's seeds are
updated), and the recorded ``Follower`` is kept.

Under each table a provenance line (:func:`sb3_ranch.experiments.run_tables.measured_with`: each row's
hyperparameter file and optimizer, budget, seeds, episodes, commits) read from the grids' per-run
summaries (``--summaries``; by default each ``OUT/summary.json``, with ``--from-json`` also the committed
``results_record/ladder_*.json``): the ``--json`` record keeps only the scores, so each summary run is
matched to the score with its row, task, seed, success and ``distinct_targets`` (a summary run without one
is an error). The ``Follower``'s runs are this script's, in no summary.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.core.hints import ROLE_HINTS
from sb3_ranch.envs.episodes import run_episode
from sb3_ranch.envs.fingerprint import TUNED
from sb3_ranch.envs.scripted import make_controller
from sb3_ranch.experiments.results import load_results, read_summary
from sb3_ranch.experiments.run_tables import measured_with
from sb3_ranch.experiments.spec import EVAL_SEED_OFFSET
from sb3_ranch.experiments.stats import ranksum_test, stratified_ranksum_test
from sb3_ranch.tasks import TASKS

#: the committed per-run summaries of the ladder's grids (``--from-json``'s default ``--summaries``)
RECORDED_SUMMARIES = Path(__file__).resolve().parents[1] / "results_record"
RECORDED_PATTERN = "ladder_*.json"
#: rows read from the grids, learners first
LEARNERS = ("MADDQN", "IDDQN")
SCRIPTED = ("Greedy", "Claim", "Heuristic")
FOLLOWER = "Follower"
#: (row, level, task, seed) -> the summary record of that run (its provenance)
Provenance = dict[tuple[str, str, str, int], dict[str, Any]]


def follower_level(task: str) -> str:
    """The hinted level the follower reads: the role target's unit vector, herding the target itself."""
    return "target" if task == "herding" else "direction"


def ladder_order(levels: list[str]) -> list[str]:
    """The learners' levels from most help to least (``ROLE_HINTS``' order), a labelled variant such as
    ``"none, team reward"`` after its base level and otherwise in the order given; unknown labels last."""

    def rank(level: str) -> int:
        base = level.split(",")[0].strip()
        return ROLE_HINTS.index(base) if base in ROLE_HINTS else len(ROLE_HINTS)

    return sorted(levels, key=rank)  # stable: variants keep their order


def grid_scores(levels: dict[str, Path]) -> dict[tuple[str, str, str], dict[int, dict[str, float]]]:
    """``(row, level, task) -> {seed: {"success": ..., "distinct_targets": ...}}`` from the grids' results
    (the scripted rows under the level their overrides play at, ``none``)."""
    scores: dict[tuple[str, str, str], dict[int, dict[str, float]]] = {}
    for level, out in levels.items():
        results, _ = load_results(out)
        for result in results:
            spec, summary = result["spec"], result["summary"]
            row = spec["algorithm"]
            key = (row, "none" if row in SCRIPTED else level, spec["task"])
            scores.setdefault(key, {})[spec["seed"]] = {
                "success": summary["success_rate"],
                "distinct_targets": summary.get("task/distinct_targets", float("nan")),
            }
    return scores


def follower_scores(task: str, seeds: list[int], episodes: int) -> dict[int, dict[str, float]]:
    """The follower on the evaluation episodes of each seed (env seeds of :data:`EVAL_SEED_OFFSET`)."""
    kwargs = {key: value for key, value in TUNED[task].items() if not key.startswith("obs_role_")}
    env = make_parallel_env(task, **kwargs, role_hints=follower_level(task))
    policy = make_controller("follower", task)
    out = {}
    for seed in seeds:
        first = EVAL_SEED_OFFSET + 1000 * seed
        wins = [run_episode(env, policy.act, first + i).success for i in range(episodes)]
        out[seed] = {"success": float(np.mean(wins)), "distinct_targets": float("nan")}
    env.close()
    return out


def _cell(per_seed: dict[int, dict[str, float]], key: str) -> float:
    return float(np.mean([v[key] for v in per_seed.values()]))


def table_rows(task: str, levels: list[str]) -> list[tuple[str, str]]:
    """``(row, level)`` in table order: the follower, the learners level by level, the scripted rows."""
    learners = [(row, level) for level in levels for row in LEARNERS]
    return [(FOLLOWER, follower_level(task)), *learners, *((row, "none") for row in SCRIPTED)]


def task_table(task: str, scores: dict, levels: list[str]) -> list[str]:
    """The Markdown rows of one task."""
    greedy = [v["success"] for v in scores.get(("Greedy", "none", task), {}).values()]
    lines = [
        f"| {task} | row | level | success (seed mean) | per seed | `distinct_targets` | minus Greedy | p |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row, level in table_rows(task, levels):
        per_seed = scores.get((row, level, task))
        if not per_seed:
            continue
        values = [per_seed[s]["success"] for s in sorted(per_seed)]
        versus = row in LEARNERS and bool(greedy)
        pvalue = ranksum_test(values, greedy).pvalue if versus else float("nan")
        # rounded to an int first, so a lead below half a point prints as "+0", never "-0"
        gap = f"{round(100 * (np.mean(values) - np.mean(greedy))):+d} points" if versus else "-"
        distinct = _cell(per_seed, "distinct_targets")
        lines.append(
            f"| | {row} | {level} | {100 * np.mean(values):.0f} % | "
            f"{' / '.join(f'{100 * v:.0f}' for v in values)} | "
            f"{'-' if np.isnan(distinct) else f'{distinct:.2f}'} | {gap} | "
            f"{'-' if np.isnan(pvalue) else f'{pvalue:.4f}'} |"
        )
    return lines


def _same(a: float | None, b: float | None) -> bool:
    """Equal, ``None`` and NaN counting as one missing value."""
    a = float("nan") if a is None else float(a)
    b = float("nan") if b is None else float(b)
    return a == b or (np.isnan(a) and np.isnan(b))


def match_summaries(scores: dict, records: list[dict[str, Any]]) -> Provenance:
    """Each summary run's score: the ``(row, level, task, seed)`` with its row, task, seed, success and
    ``distinct_targets`` (several levels if they share the run).

    :param records: the ``records`` of the grids' ``summary.json`` files
    :raises ValueError: for a summary run that matches no score (not a run of these tables)
    """
    matched: Provenance = {}
    for record in records:
        row, task, seed = record["algorithm"], record["task"], record["seed"]
        keys = [
            (row, level, task, seed)
            for (r, level, t), per_seed in scores.items()
            if r == row and t == task and seed in per_seed
            and _same(per_seed[seed]["success"], record["success_rate"])
            and _same(per_seed[seed]["distinct_targets"], record.get("task/distinct_targets"))
        ]  # fmt: skip
        if not keys:
            raise ValueError(
                f"{row} on {task}, seed {seed}: a summary run that matches no score of the ladder"
            )
        matched.update(dict.fromkeys(keys, record))
    return matched


def provenance_line(provenance: Provenance, keys: list[tuple[str, str, str, int]]) -> str:
    """The :func:`measured_with` line of the runs ``keys`` that a summary carries, then the rows it lacks."""
    found = [provenance[key] for key in keys if key in provenance]
    rows = list(dict.fromkeys(record["algorithm"] for record in found))
    tasks = list(dict.fromkeys(record["task"] for record in found))
    lacking = [key for key in keys if key not in provenance]
    others = list(dict.fromkeys(f"{row} ({level})" for row, level, *_ in lacking if row != FOLLOWER))
    line = measured_with(found, rows, tasks) if found else "No run of this table is in the summaries."
    if others:
        line += f" Not in the summaries: {', '.join(others)}."
    if any(row == FOLLOWER for row, *_ in lacking):
        line += f" The {FOLLOWER} is played by this script (in no summary)."
    return line


def write_figure(scores: dict, levels: list[str], path: Path) -> None:
    """Success by row and level, one panel per task: horizontal bars at the seed mean (table order, top to
    bottom), dots at the seeds, the 80 % goal dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys_per_task = [[key for key in table_rows(task, levels) if scores.get((*key, task))] for task in TASKS]
    height = 1.2 + 0.24 * max(len(keys) for keys in keys_per_task)
    fig, axes = plt.subplots(1, len(TASKS), figsize=(5.0 * len(TASKS), height), sharex=True)
    for ax, task, keys in zip(axes, TASKS, keys_per_task, strict=True):
        for y, (row, level) in enumerate(keys):
            values = [v["success"] for v in scores[(row, level, task)].values()]
            ax.barh(y, 100 * np.mean(values), color="tab:blue" if row in LEARNERS else "tab:gray")
            ax.scatter(100 * np.asarray(values), np.full(len(values), y), color="black", s=8, zorder=3)
        ax.set_yticks(range(len(keys)), [f"{r} · {lv}" for r, lv in keys], fontsize=7)
        ax.invert_yaxis()
        ax.set_title(task)
        ax.axvline(80, color="tab:red", lw=0.8, ls="--")
        ax.set_xlabel("greedy success (%)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def scores_from_json(path: Path) -> tuple[dict[tuple[str, str, str], dict[int, dict[str, float]]], list[str]]:
    """The scores and the learners' levels (in order) that ``--json`` wrote."""
    scores: dict[tuple[str, str, str], dict[int, dict[str, float]]] = {}
    levels: list[str] = []
    for item in json.loads(path.read_text(encoding="utf-8")):
        values = {
            key: float("nan") if item[key] is None else item[key] for key in ("success", "distinct_targets")
        }
        scores.setdefault((item["row"], item["level"], item["task"]), {})[item["seed"]] = values
        if item["row"] in LEARNERS and item["level"] not in levels:
            levels.append(item["level"])
    return scores, levels


def write_json(scores: dict, levels: list[str], path: Path) -> None:
    """One line per row, level, task and seed, learners' levels in table order (``--from-json`` reads it)."""
    order = {level: index for index, level in enumerate(levels)}
    flat: list[dict[str, Any]] = [
        {"row": row, "level": level, "task": task, "seed": seed,
         **{key: None if np.isnan(value) else value for key, value in values.items()}}
        for (row, level, task), per_seed in sorted(
            scores.items(), key=lambda item: (order.get(item[0][1], len(order)), item[0])
        )
        for seed, values in sorted(per_seed.items())
    ]  # fmt: skip
    path.write_text(json.dumps(flat, indent=1) + "\n", encoding="utf-8")


def learner_table(scores: dict, levels: list[str]) -> list[str]:
    """IDDQN against MADDQN at every level both ran: the gap per task, the exact two-sided rank-sum p per
    task and the exact stratified (van Elteren) p over the tasks."""
    first, second = LEARNERS[1], LEARNERS[0]
    lines = [
        f"| level | {first} minus {second}, points per task | p per task | stratified p over tasks |",
        "|---|---|---|---|",
    ]
    for level in levels:
        pairs = {
            t: ([v["success"] for v in scores[(first, level, t)].values()],
                [v["success"] for v in scores[(second, level, t)].values()])
            for t in TASKS
            if scores.get((first, level, t)) and scores.get((second, level, t))
        }  # fmt: skip
        if not pairs:
            continue
        gaps = " / ".join(
            f"{round(100 * (np.mean(pairs[t][0]) - np.mean(pairs[t][1]))):+d}" if t in pairs else "-"
            for t in TASKS
        )
        per_task = " / ".join(f"{ranksum_test(*pairs[t]).pvalue:.4f}" if t in pairs else "-" for t in TASKS)
        # over the tasks the level ran, each stratum a task; one task: its own test above
        both = list(pairs.values())
        stratified = stratified_ranksum_test([x for x, _ in both], [y for _, y in both]).pvalue
        lines.append(f"| {level} | {gaps} | {per_task} | {f'{stratified:.4f}' if len(both) > 1 else '-'} |")
    return lines


def tables(scores: dict, levels: list[str], provenance: Provenance | None = None) -> str:
    """Every task's Markdown table, then the learners' test table, a blank line between them; with
    ``provenance`` (:func:`match_summaries`) each table followed by its :func:`provenance_line`."""
    blocks = [task_table(task, scores, levels) for task in TASKS] + [learner_table(scores, levels)]
    if provenance is not None:
        per_task = [
            [(row, level, task, seed) for row, level in table_rows(task, levels)
             for seed in sorted(scores.get((row, level, task), {}))]
            for task in TASKS
        ]  # fmt: skip
        # the learners' test table: both learners at every level and task both ran
        both = {
            (level, task) for level in levels for task in TASKS
            if all(scores.get((row, level, task)) for row in LEARNERS)
        }  # fmt: skip
        learners = [key for keys in per_task for key in keys if key[0] in LEARNERS and key[1:3] in both]
        for block, keys in zip(blocks, [*per_task, learners], strict=True):
            block += ["", provenance_line(provenance, keys)] if keys else []
    return "\n\n".join("\n".join(block) for block in blocks)


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--level", action="append", default=[], help="LEVEL=OUT of a compare grid")
    parser.add_argument("--episodes", type=int, default=20, help="follower episodes per seed (the grids' 20)")
    parser.add_argument("--figure", type=Path, help="write the figure here (PNG)")
    parser.add_argument("--json", type=Path, help="write the per-seed scores here")
    parser.add_argument("--from-json", type=Path, help="rebuild tables and figure from a --json file")
    parser.add_argument(
        "--summaries",
        type=Path,
        nargs="+",
        help="the grids' summary.json files, for the provenance lines (default: each OUT/summary.json; "
        "with --from-json also results_record/ladder_*.json)",
    )
    args = parser.parse_args()
    if args.from_json is None and not args.level:
        parser.error("give --level LEVEL=OUT (one per grid) or --from-json FILE")
    levels: dict[str, Path] = {}
    for item in args.level:
        level, _, out = item.partition("=")
        if not out or not Path(out).is_dir():
            parser.error(f"--level wants LEVEL=OUT with an existing folder, got {item!r}")
        levels[level] = Path(out)
    summaries = list(args.summaries or [])
    if args.summaries is None:  # each grid's own summary
        summaries = [out / "summary.json" for out in levels.values() if (out / "summary.json").is_file()]
    scores: dict[tuple[str, str, str], dict[int, dict[str, float]]] = {}
    level_names: list[str] = []
    if args.from_json is not None:
        # a recorded ladder, to which --level grids add levels (the recorded follower is kept)
        scores, level_names = scores_from_json(args.from_json)
        if args.summaries is None:
            summaries += sorted(RECORDED_SUMMARIES.glob(RECORDED_PATTERN))
    for key, per_seed in grid_scores(levels).items():
        scores.setdefault(key, {}).update(per_seed)
    level_names = ladder_order(level_names + [level for level in levels if level not in level_names])
    if args.from_json is None:
        for task in TASKS:
            seeds = sorted({s for (row, _, t), per_seed in scores.items() if t == task for s in per_seed})
            scores[(FOLLOWER, follower_level(task), task)] = follower_scores(task, seeds, args.episodes)
    records = [record for path in summaries for record in read_summary(path)["records"]]
    print(tables(scores, level_names, match_summaries(scores, records) if records else None))
    if args.figure:
        write_figure(scores, level_names, args.figure)
    if args.json:
        write_json(scores, level_names, args.json)


if __name__ == "__main__":
    main()
