"""What each replay mechanism did in the runs of a ``sb3-ranch compare`` folder, read back from the runs' own
TensorBoard files (docs/experiments.md, "The `ablations` preset"): the buffer's last logged counters and the
target network's tau, means over the seeds of each row and task.

    python studies/buffer_stats.py results/ablations --json results_record/studies/ablations_buffer.json
    python studies/buffer_stats.py --from-json results_record/studies/ablations_buffer.json  # nothing read

The buffers log ``buffer/size``, ``buffer/admitted``, ``buffer/evicted``, ``buffer/refreshed`` (TS buffer
only) and ``buffer/sample_age_mean`` (transitions added since a sampled one was added) at every log dump,
the DQN family ``train/target_tau`` at every training phase; a counter's last value is its count over the
run. A run without a TensorBoard folder, or a tag it never logged, is left out of that mean (the table
gives the number of seeds each mean is over).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from sb3_ranch.experiments.results import load_results, read_preset
from sb3_ranch.experiments.script_records import add_record_options, read_record, write_record
from sb3_ranch.experiments.spec import RunSpec
from sb3_ranch.experiments.target_schedule import TAU_TAG, run_log_folder, scalar_trace

#: record key -> the TensorBoard tag whose last value it is
COUNTERS = {
    "stored": "buffer/size",
    "admitted": "buffer/admitted",
    "evicted": "buffer/evicted",
    "refreshed": "buffer/refreshed",
    "sample_age": "buffer/sample_age_mean",
}


def run_stats(folder: Path) -> dict[str, float]:
    """One run's last counter values and its first and last tau (keys absent when never logged)."""
    stats = {}
    for key, tag in COUNTERS.items():
        _, values = scalar_trace(folder, tag)
        if len(values):
            stats[key] = float(values[-1])
    _, taus = scalar_trace(folder, TAU_TAG)
    if len(taus):
        stats["tau_first"], stats["tau_last"] = float(taus[0]), float(taus[-1])
    return stats


def collect(out: Path) -> dict[str, Any]:
    """The record of a compare folder: per finished run its row, task, seed and :func:`run_stats`."""
    results, _ = load_results(out)
    if not results:
        raise ValueError(f"{out}: no finished run of the folder's preset")
    runs, commits = [], set()
    for result in results:
        spec = RunSpec(**result["spec"])
        folder = run_log_folder(out, spec)
        if folder is None:
            continue
        commits.add((result.get("versions") or {}).get("commit"))
        stats = run_stats(folder)
        runs.append({"algorithm": spec.algorithm, "task": spec.task, "seed": spec.seed, **stats})
    preset = read_preset(out)  # a folder written without a preset orders rows and tasks as its runs
    return {
        "preset": preset.get("name", "custom"),
        "rows": preset.get("algorithms") or list(dict.fromkeys(run["algorithm"] for run in runs)),
        "tasks": preset.get("tasks") or list(dict.fromkeys(run["task"] for run in runs)),
        "n_timesteps": preset.get("n_timesteps"),
        "commits": sorted(commit for commit in commits if commit),
        "runs": runs,
    }


def _mean(runs: list[dict[str, Any]], key: str, digits: str) -> str:
    values = [run[key] for run in runs if key in run]
    return format(float(np.mean(values)), digits) if values else "–"


def table(record: dict[str, Any]) -> str:
    """One line per task and row: means over its seeds, and the provenance line."""
    lines = [
        "| task | row | seeds | stored | admitted | evicted | refreshed | mean sample age "
        "| tau, first -> last |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for task in record["tasks"]:
        for row in record["rows"]:
            runs = [r for r in record["runs"] if r["task"] == task and r["algorithm"] == row]
            if not runs:
                continue
            counts = " | ".join(_mean(runs, key, ",.0f") for key in COUNTERS)
            tau = f"{_mean(runs, 'tau_first', '.3g')} -> {_mean(runs, 'tau_last', '.3g')}"
            lines.append(f"| {task} | {row} | {len(runs)} | {counts} | {tau} |")
    lines.append(
        f"\nMeasured with: `python studies/buffer_stats.py` over the `{record['preset']}` runs' TensorBoard "
        f"files, last logged value of each counter, means over seeds; commit {', '.join(record['commits'])}."
    )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path, nargs="?", help="a sb3-ranch compare output folder")
    add_record_options(parser, "read no TensorBoard file")
    args = parser.parse_args()
    if args.from_json is not None:
        print(table(read_record(parser, args, {"preset", "rows", "tasks", "commits", "runs"})))
        return
    if args.out is None:
        parser.error("give a compare output folder, or --from-json RECORD")
    try:
        record = collect(args.out)
    except ValueError as error:
        parser.error(str(error))
    print(table(record))
    if args.json is not None:
        write_record(record, args.json)


if __name__ == "__main__":
    main()
