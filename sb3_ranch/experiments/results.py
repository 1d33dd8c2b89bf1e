"""Result files, written, located and read in one place.

A run's folder ``OUT/runs/<task>/<row>/seed_<s>/`` holds ``result.json`` (:func:`write_json_atomic`: a
temporary file then ``os.replace``, so an interrupted write leaves no half file), ``model.zip`` and any
checkpoints. A finished run is reused (:func:`load_finished`) only if its stored spec and inputs (the
resolved hyperparameters and env kwargs) equal the run's, so an edited YAML file reruns what it changes.

A folder written by ``compare`` has ``preset.json``; :func:`load_results` reads only the results of that
preset's grid (same run spec), so runs left from another preset in the same folder (other rows, seeds or
budgets) do not mix into its report. A folder written by ``train`` has no preset: every result is read.
:func:`write_raw` writes the per-seed ``results.csv`` and ``results.json`` of a report.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sb3_ranch.experiments.presets import grid_specs, preset_from_dict
from sb3_ranch.experiments.spec import ResolvedRun, RunSpec

#: a run's record as ``result.json`` stores it (JSON data: see :mod:`sb3_ranch.experiments.training`)
Result = dict[str, Any]


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON to ``path`` through a temporary file in the same folder and ``os.replace``.

    :param path: the file to write
    :param data: JSON data (``NaN`` allowed)
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.", delete=False) as tmp:
        json.dump(data, tmp, indent=1, allow_nan=True)
        tmp.flush()
        os.fsync(tmp.fileno())
    os.replace(tmp.name, path)


def run_folder(out: str | Path, spec: RunSpec) -> Path:
    """``OUT/runs/<task>/<row>/seed_<s>``: the run's result, model and checkpoints.

    :param out: output folder of ``compare`` / ``train``
    :param spec: the run
    """
    return Path(out) / "runs" / spec.run_id


def result_path(out: str | Path, spec: RunSpec) -> Path:
    """``OUT/runs/<task>/<row>/seed_<s>/result.json`` (in :func:`run_folder`).

    :param out: output folder of ``compare`` / ``train``
    :param spec: the run
    """
    return run_folder(out, spec) / "result.json"


def check_output_folder(option: str, path: Path) -> None:
    """Raise ``ValueError`` naming ``option`` if ``path`` exists and is not a folder (checked before a
    command prints or writes anything).

    :param option: the command-line option that gave ``path``
    :param path: a folder to be created or reused
    """
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option}: {path} exists and is not a folder")


def _read(path: Path) -> Result | None:
    """The parsed file, or ``None`` if it is missing or not JSON."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def load_finished(out: str | Path, run: ResolvedRun) -> Result | None:
    """The stored result of ``run`` if it exists, parses and was made from an equal spec and equal inputs
    (:meth:`~sb3_ranch.experiments.spec.ResolvedRun.inputs`; an edited YAML file makes it stale).

    :param out: output folder
    :param run: the resolved run
    """
    result = _read(result_path(out, run.spec))
    if result is None or result.get("spec") != run.spec.to_dict():
        return None
    if any(result.get(key) != value for key, value in run.inputs().items()):
        return None
    return result


def result_beside(model_path: Path) -> Result:
    """The ``result.json`` beside a model (a run of ``train`` / ``compare``), or ``{}``.

    :param model_path: a ``model.zip`` (or checkpoint) in a run folder
    """
    path = Path(model_path).parent / "result.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def read_preset(out: str | Path) -> dict[str, Any]:
    """The preset ``compare`` stored in ``out/preset.json`` (empty for a folder written by ``train``).

    :param out: output folder
    """
    path = Path(out) / "preset.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def load_results(out: str | Path) -> tuple[list[Result], int]:
    """The run results below ``out/runs`` (sorted by path) that belong to the folder's preset grid.

    :param out: output folder
    :return: the results and the number of result files ignored because they are outside the grid.
    """
    paths = sorted(Path(out).glob("runs/*/*/seed_*/result.json"))
    results = [json.loads(path.read_text(encoding="utf-8")) for path in paths]
    preset = read_preset(out)
    if not preset:
        return results, 0
    grid = [spec.to_dict() for spec in grid_specs(preset_from_dict(preset, "preset.json"))]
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

    :param results: the run results
    :param out: the report's folder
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
