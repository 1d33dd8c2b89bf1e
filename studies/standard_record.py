"""The `standard` preset's comparison, assembled from the recorded grids that ran its runs.

    python studies/standard_record.py             # print its tables (success, per task, aggregate)

`sb3-ranch compare --preset standard --out results/standard --jobs 2` runs the whole comparison in one
folder (13 rows x 3 tasks x 5 report seeds). Its runs were trained by smaller grids with equal run specs
(the preset cut to a few rows, or the hint ladder's grids whose resolved inputs are equal), each recorded
under ``results_record/``. :data:`SOURCES` says which record holds each row's runs on each task; this script
takes them from there (nothing is copied into another record), checks each run's seed, budget and
evaluation episodes against the preset's own run specs, and builds the tables exactly as ``sb3-ranch
report`` would from one folder. A row with no recorded runs on a task shows ``–``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sb3_ranch.experiments.presets import grid_specs, load_preset
from sb3_ranch.experiments.results import SUMMARY_VERSION, read_summary
from sb3_ranch.experiments.tables import summary_tables

RECORDS = Path(__file__).resolve().parents[1] / "results_record"
#: the preset whose tables this builds: its rows, tasks, seeds and run specs are the reference
PRESET = load_preset("standard")
TASKS = PRESET.tasks
#: the tables this study prints, in order (``sb3-ranch report``'s names): greedy success per seed, the
#: paper's layout per task (IQM [95 % CI] and Holm-adjusted p vs IDDQN), the aggregate over the tasks
TABLES = ("success", *TASKS, "aggregate")


def _same(record: str, row: str | None = None) -> dict[str, tuple[str, str | None]]:
    return {task: (record, row) for task in TASKS}


#: row -> task -> (record under results_record/, the row's name in that record; None: the same name).
#: IDDQN's runs ran under the row name ``IDDQN-admit-when-full-fifo-eviction``, IDDQN's mechanism
#: defaults written out onto ``iddqn.yml`` (the same resolved settings as ``IDDQN`` today).
SOURCES: dict[str, dict[str, tuple[str, str | None]]] = {
    "IDDQN": _same("candidate_default_levels", "IDDQN-admit-when-full-fifo-eviction"),
    "MADDQN": {
        "patrol": ("ctde_report", None),
        "interception": ("ladder_none_team_reward", None),
        "herding": ("ctde_report", None),
    },
    **{row: _same("standard_rest") for row in ("MADQN", "PER-DDQN", "ISTD3", "Heuristic")},
    **{
        row: {
            "patrol": ("ctde_report", None),
            "interception": ("ctde_report_interception", None),
            "herding": ("ctde_report", None),
        }
        for row in ("VDN", "QMIX", "IPPO", "MAPPO", "MATD3", "Greedy", "Claim")
    },
}


def expected_runs() -> dict[tuple[str, str, int], tuple[int, int]]:
    """(row, task, seed) -> (n_timesteps, eval_episodes) of every run of the ``standard`` preset."""
    return {
        (spec.algorithm, spec.task, spec.seed): (spec.n_timesteps, spec.eval_episodes)
        for spec in grid_specs(PRESET)
    }


def _runs(record: Mapping[str, Any], recorded_row: str, task: str) -> list[dict[str, Any]]:
    return [r for r in record["records"] if r["algorithm"] == recorded_row and r["task"] == task]


def summary(records: Path = RECORDS) -> dict[str, Any]:
    """The ``standard`` preset's summary (``summary.json``'s layout) from the records of :data:`SOURCES`.

    :param records: the results record folder
    :raises ValueError: if a source run's seed, budget or episodes differ from the preset's run spec, or a
        source lacks some of the preset's seeds
    """
    preset, expected = PRESET, expected_runs()
    unknown = set(SOURCES) - set(preset.algorithms)
    if unknown:
        raise ValueError(f"SOURCES names rows the standard preset does not run: {sorted(unknown)}")
    read: dict[str, dict[str, Any]] = {}
    chosen = []
    for row in preset.algorithms:
        for task, (name, recorded_row) in SOURCES.get(row, {}).items():
            if name not in read:  # each record read once
                read[name] = read_summary(records / f"{name}.json")
            record = read[name]
            runs = _runs(record, recorded_row or row, task)
            if sorted(r["seed"] for r in runs) != sorted(preset.seeds):
                raise ValueError(f"{name}.json: {row} on {task} has seeds {[r['seed'] for r in runs]}")
            for run in runs:
                budget = (int(run["n_timesteps"]), int(run["eval_episodes"]))
                if budget != expected[(row, task, run["seed"])]:
                    raise ValueError(f"{name}.json: {row} on {task} seed {run['seed']} ran {budget}")
                chosen.append({**run, "algorithm": row})
    return {
        "version": SUMMARY_VERSION,
        "preset": preset.name,
        "description": preset.description,
        "rows": list(preset.algorithms),
        "tasks": list(preset.tasks),
        "records": chosen,
    }


def tables(records: Path = RECORDS) -> str:
    """The study's tables as Markdown, one after the other (:data:`TABLES`); the provenance line
    ("Measured with: ...") once, under the first, since every table reads the same runs."""
    built = summary_tables(summary(records))
    first, *rest = (built[name] for name in TABLES)
    return "\n\n".join([first, *(_without_provenance(text) for text in rest)])


def _without_provenance(table: str) -> str:
    return "\n".join(line for line in table.splitlines() if not line.startswith("Measured with:")).rstrip()


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--records", type=Path, default=RECORDS, help="results record folder")
    args = parser.parse_args()
    print(tables(args.records))
    return 0


if __name__ == "__main__":
    sys.exit(main())
