"""The scripts' records (``sb3_ranch.experiments.script_records``): a record written is the record read, and
a wrong file or option pair is an argparse error naming it, through a script's real command line."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from sb3_ranch.experiments.script_records import write_record

ROOT = Path(__file__).resolve().parents[2]


def _from_json(script: str, *args: str) -> subprocess.CompletedProcess:
    command = [sys.executable, str(ROOT / script), *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_a_written_record_prints_its_table(tmp_path):
    record = {
        "commit": "abc",
        "load_average_start": 0.5,
        "load_average_end": 1.5,
        "rows": [
            {"class": "DDQN", "seed": 3, "steps": 16000, "mean_reward": 271.25, "cpu_s": 11.4, "wall_s": 12.0}
        ],
    }
    path = tmp_path / "deep" / "learning.json"
    write_record(record, path)
    assert json.loads(path.read_text()) == record
    done = _from_json("benchmarks/bench_learning.py", "--from-json", str(path))
    assert done.returncode == 0, done.stderr
    assert "| DDQN | 3 | 16000 | 271.2 | 11.4 | 12.0 |" in done.stdout
    assert "load average 0.5 -> 1.5; commit abc." in done.stdout


@pytest.mark.parametrize(
    ("script", "record"),
    [
        ("studies/tau_trace.py", "results_record/benchmarks/floor.json"),  # another script's record
        ("benchmarks/bench_floor.py", "results_record/studies/tau_trace.json"),
        ("benchmarks/bench_learning.py", "no/such/record.json"),
    ],
)
def test_a_wrong_record_is_an_error_naming_it(script, record):
    done = _from_json(script, "--from-json", record)
    assert done.returncode == 2
    assert f"--from-json: {record} is missing or not a record of this script" in done.stderr


def test_from_json_takes_no_json(tmp_path):
    done = _from_json(
        "studies/tau_trace.py",
        "--from-json",
        "results_record/studies/tau_trace.json",
        "--json",
        str(tmp_path / "x"),
    )
    assert done.returncode == 2 and "takes no --json" in done.stderr
    assert not (tmp_path / "x").exists()
