"""The target network's schedule over each run, read back from the runs' own TensorBoard files.

DDQN and IDDQN log the Polyak coefficient in force, ``train/target_tau``, at every training phase
(``docs/algorithm.md``). IDDQN's adaptive target update moves it with the rule's hardness; the fixed schedule
(``adaptive_target_update=False``, MADDQN, PER-DDQN) keeps it constant. The report shows, per row and task,
tau at the start, a quarter, half, three quarters and the end of each run's log (mean over seeds) and its
range, so that a reader sees whether the rule moved tau at all and how far from the configured value.

A run's log is ``OUT/tensorboard/<task>_<row>_seed<s>_<n>``; when a run was redone (an interrupted or stale
run), the folder with the largest ``<n>`` is the finished run's.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tensorboard.compat.proto.event_pb2 import Event

from sb3_ranch.experiments.spec import RunSpec

TAU_TAG = "train/target_tau"
#: points of a run's log at which tau is shown (fractions of its logged training phases)
FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)
_RECORD_HEADER = 12  # TFRecord: uint64 length, uint32 CRC of the length; then data, uint32 CRC of the data


def run_log_folder(out: Path, spec: RunSpec) -> Path | None:
    """The TensorBoard folder of a run (the newest ``_<n>``), or ``None`` if it has none."""
    prefix = f"{spec.tensorboard_name}_"
    candidates = [
        path
        for path in (out / "tensorboard").glob(f"{prefix}*")
        if path.is_dir() and path.name[len(prefix) :].isdigit()
    ]
    return max(candidates, key=lambda path: int(path.name[len(prefix) :]), default=None)


def _records(path: Path) -> Iterator[bytes]:
    """The serialized events of one TFRecord event file (a truncated last record, still being written, is
    left out)."""
    data = path.read_bytes()
    position = 0
    while position + _RECORD_HEADER <= len(data):
        length = int.from_bytes(data[position : position + 8], "little")
        start = position + _RECORD_HEADER
        if start + length + 4 > len(data):
            return
        yield data[start : start + length]
        position = start + length + 4


def scalar_trace(folder: Path, tag: str = TAU_TAG) -> tuple[np.ndarray, np.ndarray]:
    """Timesteps and values of one scalar in a TensorBoard folder (empty arrays if it was never logged).

    Only the records that contain the tag's bytes are parsed: a run's file holds ~3 x 10^4 events of other
    scalars, and parsing them all (TensorBoard's ``EventAccumulator``) takes ~1 s per run. TensorBoard's
    ``RawEventFileLoader`` yields the same records but checks each CRC in Python (0.6 s per run against
    0.015 s here); the files are our own runs', so :func:`_records` skips the CRCs.
    """
    needle = tag.encode()
    steps, values = [], []
    for path in sorted(folder.glob("events.out.tfevents.*")):
        for record in _records(path):
            if needle not in record:
                continue
            event = Event.FromString(record)
            for value in event.summary.value:
                if value.tag != tag:
                    continue
                steps.append(event.step)  # SB3's writer stores simple_value; newer writers a tensor
                tensor_value = value.tensor.float_val[0] if value.tensor.float_val else float("nan")
                values.append(value.simple_value if value.HasField("simple_value") else tensor_value)
    return np.array(steps, dtype=np.int64), np.array(values, dtype=np.float64)


def tau_summary(values: np.ndarray) -> dict[str, float]:
    """tau at :data:`FRACTIONS` of the log, its minimum, maximum and number of distinct values."""
    at = {f"at_{f:g}": float(values[round(f * (len(values) - 1))]) for f in FRACTIONS}
    return {**at, "min": float(values.min()), "max": float(values.max()), "distinct": len(np.unique(values))}


def collect(out: Path, results: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], list[dict[str, float]]]:
    """``{(row, task): [tau summary of each seed's run]}`` for the runs whose log has :data:`TAU_TAG`."""
    summaries: dict[tuple[str, str], list[dict[str, float]]] = {}
    for result in results:
        spec = RunSpec(**result["spec"])
        folder = run_log_folder(out, spec)
        if folder is None:
            continue
        _, values = scalar_trace(folder)
        if len(values):
            summaries.setdefault((spec.algorithm, spec.task), []).append(tau_summary(values))
    return summaries


def schedule_lines(
    out: Path, results: Sequence[Mapping[str, Any]], rows: Sequence[str], tasks: Sequence[str]
) -> list[str]:
    """The report's section: one table row per (task, row) with a logged tau, means over seeds."""
    summaries = collect(out, results)
    if not summaries:
        return []
    header = " | ".join(f"{100 * f:g} %" for f in FRACTIONS)
    lines = [
        "## Target network schedule",
        "",
        f"`{TAU_TAG}` from each run's TensorBoard file: the Polyak coefficient in force at that point of",
        "the run's training phases (mean over seeds), its range over all seeds' runs and the most distinct",
        "values one run took. A constant tau is the fixed schedule; IDDQN's adaptive rule moves it.",
        "",
        f"| Task | Row | seeds | tau at {header} | min - max | distinct values |",
        "|---|---|---|" + "---|" * len(FRACTIONS) + "---|---|",
    ]
    for task in tasks:
        for row in rows:
            runs = summaries.get((row, task))
            if not runs:
                continue
            means = " | ".join(f"{np.mean([r[f'at_{f:g}'] for r in runs]):.4g}" for f in FRACTIONS)
            low, high = min(r["min"] for r in runs), max(r["max"] for r in runs)
            distinct = max(r["distinct"] for r in runs)
            lines.append(f"| {task} | {row} | {len(runs)} | {means} | {low:.4g} - {high:.4g} | {distinct} |")
    return [*lines, ""]
