"""A tuning table of one-seed settings: one column per setting, the choice. Used for the centralised-training
rows' tuning (docs/tuning/ctde.md) and interception's levers (studies/interception_levers/,
docs/tuning/coordination.md).

    sb3-ranch compare --preset studies/ctde_tuning/T0.yml --out results/ctde_tuning/T0 --jobs 2
    cp results/ctde_tuning/T0/summary.json results_record/ctde_tuning/T0.json    # T1-T3 alike
    python studies/ctde_tuning.py results_record/ctde_tuning/T*.json

Each record is the ``summary.json`` of one setting's grid (``sb3-ranch report``), all on the tuning seed.
The table gives per row and task the greedy success of every setting (with the eqs. 8-10 return of the
evaluation episodes in brackets) and the chosen setting: the highest success, ties broken by the higher
return, then by the lower setting number (the files first). Settings missing from the records are shown
as ``-`` and are not candidates. Under the table the provenance line of the records' runs
(:func:`sb3_ranch.experiments.run_tables.measured_with`: each row's file and optimizer, budgets, seeds,
episodes, commits) and the settings' presets, which override the files' keys.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sb3_ranch.experiments.run_tables import measured_with

#: one record's cells: (row, task) -> (success rate, eqs. 8-10 return)
Cells = dict[tuple[str, str], tuple[float, float]]


def setting_name(preset: str) -> str:
    """``ctde-tuning-T2`` -> ``T2`` (the preset's name carries the setting)."""
    return preset.rsplit("-", 1)[-1]


def preset_folder(preset: str) -> str:
    """``ctde-tuning-T2`` -> ``ctde_tuning``: the folder under ``studies/`` holding the setting's preset."""
    return preset.rsplit("-", 1)[0].replace("-", "_")


def read_setting(path: Path) -> tuple[str, Cells]:
    """The setting's name and its cells; one seed per row and task (the tuning seed), else ``ValueError``."""
    data = json.loads(path.read_text(encoding="utf-8"))
    cells: Cells = {}
    for record in data["records"]:
        key = (record["algorithm"], record["task"])
        if key in cells:
            raise ValueError(f"{path}: {key[0]} on {key[1]} has more than one run; a setting has one seed")
        cells[key] = (float(record["success_rate"]), float(record["paper_return"]))
    return setting_name(data["preset"]), cells


def choose(per_setting: Mapping[str, tuple[float, float]], order: Sequence[str]) -> str:
    """The chosen setting of one row and task: highest success, then return, then the earlier setting."""
    ranked = [name for name in order if name in per_setting]
    return max(ranked, key=lambda name: (*per_setting[name], -order.index(name)))


def table(settings: Mapping[str, Cells]) -> str:
    """The Markdown table: row, task, each setting's success [return], the choice."""
    order = sorted(settings)
    keys = sorted({key for cells in settings.values() for key in cells})
    lines = [
        "| row | task | " + " | ".join(order) + " | chosen |",
        "|---|---|" + "---|" * len(order) + "---|",
    ]
    for row, task in keys:
        per_setting = {name: cells[(row, task)] for name, cells in settings.items() if (row, task) in cells}
        shown = [
            f"{100 * per_setting[name][0]:.0f} % [{per_setting[name][1]:.1f}]" if name in per_setting else "-"
            for name in order
        ]
        lines.append(f"| {row} | {task} | " + " | ".join(shown) + f" | {choose(per_setting, order)} |")
    return "\n".join(lines)


def provenance(paths: Sequence[Path]) -> str:
    """The :func:`measured_with` line of every run of the records (rows sorted by name), then the presets."""
    summaries = [json.loads(path.read_text(encoding="utf-8")) for path in paths]
    records = [record for summary in summaries for record in summary["records"]]
    rows = sorted({record["algorithm"] for record in records})
    tasks = sorted({record["task"] for record in records})
    presets = sorted(summary["preset"] for summary in summaries)
    folders = sorted({preset_folder(preset) for preset in presets})
    where = ", ".join(f"`studies/{folder}/<setting>.yml`" for folder in folders)
    return (
        f"{measured_with(records, rows, tasks)} Settings: the presets {', '.join(presets)} "
        f"({where}), whose `hyperparameters` (if any) override the files' keys."
    )


def text(paths: Sequence[Path]) -> str:
    """The table of the records and its provenance line, as printed (and shown in docs/tuning/ctde.md).

    :raises ValueError: two records of one setting, or a setting with two seeds of one cell
    """
    settings: dict[str, Any] = {}
    for path in paths:
        name, cells = read_setting(path)
        if name in settings:
            raise ValueError(f"two records of setting {name}")
        settings[name] = cells
    return f"{table(settings)}\n\n{provenance(paths)}"


def main(argv: Sequence[str] | None = None) -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("records", nargs="+", type=Path, help="summary.json of each setting's grid")
    args = parser.parse_args(argv)
    try:
        print(text(args.records))
    except ValueError as error:
        parser.error(str(error))


if __name__ == "__main__":
    main()
