"""Result files, written, located and read in one place.

A run's folder ``OUT/runs/<task>/<row>/seed_<s>/`` holds ``result.json`` (:func:`write_json_atomic`: a
temporary file then ``os.replace``, so an interrupted write leaves no half file), ``model.zip`` and any
checkpoints. A finished run is reused (:func:`load_finished`) only if its stored spec and inputs (the
resolved hyperparameters and env kwargs) equal the run's, so an edited YAML file reruns what it changes.

A folder written by ``compare`` has ``preset.json``; :func:`load_results` reads only the results of that
preset's grid (same run spec), so runs left from another preset in the same folder (other rows, seeds or
budgets) do not mix into its report. A folder written by ``train`` has no preset: every result is read.
:func:`write_raw` writes the per-seed ``results.csv`` and ``results.json`` of a report and
``marl_eval.json``, the same runs in marl-eval's raw-data layout (``{env: {task: {algorithm: {seed_<s>:
{"step_<k>": {"step_count", metric: [...]}, "absolute_metrics": {metric: [one value per episode]}}}}}}``,
Gorsane et al. 2022; rliable's tools read it through marl-eval). :func:`write_summary` writes
``summary.json``: the per-run records with compact learning curves and the table order, kilobytes, the
form ``results_record/`` keeps and ``sb3-ranch tables`` rebuilds the docs' tables from
(:func:`read_summary`).
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sb3_ranch.experiments.algorithms import get_algorithm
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


#: environment name of the marl-eval file
MARL_EVAL_ENV = "sb3_ranch"
#: marl-eval metric name -> per-episode value of a result's episode record
_EPISODE_METRICS = {
    "return": lambda e: e["team_return"],  # the training reward's team return
    "paper_return": lambda e: e["task_metrics"].get("paper_return", float("nan")),  # eqs. (8)-(10)
    "success_rate": lambda e: float(e["success"]),
    "completion_time": lambda e: e["completion_time"],
    "path_length": lambda e: e["path_length"],
}
#: curve point keys kept in summary.json and marl_eval.json ("return" there is ``team_return``)
CURVE_KEYS = ("timesteps", "success_rate", "team_return", "completion_time", "path_length")
SUMMARY_VERSION = 1


def hparams_file(spec: Mapping[str, Any]) -> str | None:
    """The hyperparameter file a run was resolved from: its ``hparams_path`` or ``zoo_hparams/<key>.yml``
    (``None`` for the heuristic).

    :param spec: a run's stored spec
    """
    if spec.get("hparams_path"):
        return str(spec["hparams_path"])
    key = get_algorithm(spec["algorithm"]).hparams_key
    return None if key is None else f"zoo_hparams/{key}.yml"


def optimizer_label(hyperparameters: Mapping[str, Any] | None) -> str | None:
    """``"Adam"``, ``"Adam (fused)"``, ... from a run's resolved hyperparameters (SB3's default optimizer
    class is Adam); ``None`` for the heuristic.

    :param hyperparameters: the run's stored ``hyperparameters``
    """
    if hyperparameters is None:
        return None
    policy_kwargs = hyperparameters.get("policy_kwargs") or {}
    name = str(policy_kwargs.get("optimizer_class", "adam"))
    options = policy_kwargs.get("optimizer_kwargs") or {}
    label = {"adam": "Adam", "adamw": "AdamW", "rmsprop": "RMSprop", "sgd": "SGD"}.get(name.lower(), name)
    flags = [key if value is True else f"{key}={value}" for key, value in sorted(options.items())]
    return f"{label} ({', '.join(flags)})" if flags else label


def _record(result: Mapping[str, Any]) -> dict[str, Any]:
    spec = result["spec"]
    versions = dict(result.get("versions") or {})
    return {
        "algorithm": spec["algorithm"],
        "task": spec["task"],
        "seed": spec["seed"],
        "n_timesteps": spec["n_timesteps"],
        "eval_episodes": spec["eval_episodes"],
        "curve_episodes": spec.get("curve_episodes"),
        "hparams_file": hparams_file(spec),
        "optimizer": optimizer_label(result.get("hyperparameters")),
        **result["summary"],
        "train_seconds": result["timing"]["train_seconds"],
        "eval_seconds": result["timing"]["eval_seconds"],
        "cpu_seconds": result["timing"].get("cpu_seconds", float("nan")),
        "commit": versions.get("commit"),
        "versions": versions,
    }


def _compact_curve(curve: Sequence[Mapping[str, Any]]) -> list[dict[str, float]]:
    return [{key: point[key] for key in CURVE_KEYS if key in point} for point in curve]


def marl_eval_data(results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The runs in marl-eval's raw-data layout: per seed one ``step_<k>`` per learning-curve point (the
    point's mean over its episodes, as a one-element list: curve points keep no episodes) and
    ``absolute_metrics`` with one value per final evaluation episode.

    :param results: the run results
    """
    data: dict[str, Any] = {}
    for result in results:
        spec, run = result["spec"], {}
        for k, point in enumerate(result["curve"]):
            step = {"step_count": int(point["timesteps"])}
            step.update({key.replace("team_", ""): [point[key]] for key in CURVE_KEYS[1:] if key in point})
            run[f"step_{k}"] = step
        run["absolute_metrics"] = {
            name: [value(episode) for episode in result["episodes"]]
            for name, value in _EPISODE_METRICS.items()
        }
        tasks = data.setdefault(MARL_EVAL_ENV, {}).setdefault(spec["task"], {})
        tasks.setdefault(spec["algorithm"], {})[f"seed_{spec['seed']}"] = run
    return data


def write_raw(results: Sequence[Mapping[str, Any]], out: Path) -> list[dict[str, Any]]:
    """Write ``results.csv`` (one line per run), ``results.json`` (plus episodes and learning curves) and
    ``marl_eval.json``.

    :param results: the run results
    :param out: the report's folder
    :return: the per-run records (``results.json`` without episodes and curves).
    """
    records = [_record(result) for result in results]
    flat = [{k: v for k, v in record.items() if not isinstance(v, dict)} for record in records]
    columns = list(dict.fromkeys(key for record in flat for key in record))
    with (out / "results.csv").open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=columns)
        writer.writeheader()
        writer.writerows(flat)
    detailed = [
        {**record, "episodes": result["episodes"], "curve": result["curve"]}
        for record, result in zip(records, results, strict=True)
    ]
    (out / "results.json").write_text(json.dumps(detailed, indent=1), encoding="utf-8")
    (out / "marl_eval.json").write_text(json.dumps(marl_eval_data(results)), encoding="utf-8")
    return records


def write_summary(
    out: Path,
    records: Sequence[Mapping[str, Any]],
    results: Sequence[Mapping[str, Any]],
    rows: Sequence[str],
    tasks: Sequence[str],
) -> Path:
    """Write ``summary.json``: the preset, the table order and per run its record with a compact curve.

    :param out: the report's folder
    :param records: the per-run records of :func:`write_raw`
    :param results: the run results (same order)
    :param rows: rows in table order
    :param tasks: tasks in table order
    :return: the file's path
    """
    preset = read_preset(out)
    summary = {
        "version": SUMMARY_VERSION,
        "preset": preset.get("name", "custom"),
        "description": preset.get("description", ""),
        "rows": list(rows),
        "tasks": list(tasks),
        "records": [
            {**record, "curve": _compact_curve(result["curve"])}
            for record, result in zip(records, results, strict=True)
        ],
    }
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=1, allow_nan=True) + "\n", encoding="utf-8")
    return path


def read_summary(path: str | Path) -> dict[str, Any]:
    """A ``summary.json`` (of a report folder or ``results_record/``), checked for its keys.

    :param path: the file
    :raises ValueError: if it is not a summary of this version
    """
    summary = json.loads(Path(path).read_text(encoding="utf-8"))
    missing = {"version", "rows", "tasks", "records"} - set(summary)
    if missing or summary["version"] != SUMMARY_VERSION:
        raise ValueError(
            f"{path}: not a summary.json of version {SUMMARY_VERSION} (missing {sorted(missing)})"
        )
    return summary
