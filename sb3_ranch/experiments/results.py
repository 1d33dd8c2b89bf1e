"""Saved run results: reading a compare/train folder and writing the raw per-seed CSV and JSON.

A folder written by ``compare`` has ``preset.json``; only the results of that preset's grid (same run
spec) are read, so runs left from another preset in the same folder (other rows, seeds or budgets) do
not mix into its report. A folder written by ``train`` has no preset: every result is read.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any


def read_preset(out: str | Path) -> dict[str, Any]:
    """The preset ``compare`` stored in ``out/preset.json`` (empty for a folder written by ``train``)."""
    path = Path(out) / "preset.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def _grid_specs(preset: Mapping[str, Any]) -> list[dict[str, Any]] | None:
    """The run specs (as stored in result files) of a stored preset, or ``None`` without one."""
    if not preset:
        return None
    from sb3_ranch.experiments.presets import preset_from_dict
    from sb3_ranch.experiments.runner import grid_specs

    return [spec.to_dict() for spec in grid_specs(preset_from_dict(preset, "preset.json"))]


def load_results(out: str | Path) -> tuple[list[dict[str, Any]], int]:
    """The run results below ``out/runs`` (sorted by path) that belong to the folder's preset grid.

    :return: the results and the number of result files ignored because they are outside the grid.
    """
    paths = sorted(Path(out).glob("runs/*/*/seed_*/result.json"))
    results = [json.loads(path.read_text(encoding="utf-8")) for path in paths]
    grid = _grid_specs(read_preset(out))
    if grid is None:
        return results, 0
    kept = [result for result in results if result.get("spec") in grid]
    return kept, len(results) - len(kept)


def _record(result: Mapping[str, Any]) -> dict[str, Any]:
    spec = result["spec"]
    return {
        "algorithm": spec["algorithm"],
        "task": spec["task"],
        "seed": spec["seed"],
        "n_timesteps": spec["n_timesteps"],
        "eval_episodes": spec["eval_episodes"],
        **result["summary"],
        "train_seconds": result["timing"]["train_seconds"],
        "eval_seconds": result["timing"]["eval_seconds"],
        "cpu_seconds": result["timing"].get("cpu_seconds", float("nan")),
    }


def write_raw(results: Sequence[Mapping[str, Any]], out: Path) -> list[dict[str, Any]]:
    """Write ``results.csv`` (one line per run) and ``results.json`` (plus episodes and learning curves).

    :return: the per-run records (the CSV's lines).
    """
    records = [_record(result) for result in results]
    columns = list(dict.fromkeys(key for record in records for key in record))
    with (out / "results.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=columns)
        writer.writeheader()
        writer.writerows(records)
    detailed = [
        {**record, "episodes": result["episodes"], "curve": result["curve"]}
        for record, result in zip(records, results, strict=True)
    ]
    (out / "results.json").write_text(json.dumps(detailed, indent=1), encoding="utf-8")
    return records
