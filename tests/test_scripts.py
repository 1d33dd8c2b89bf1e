"""Every script in benchmarks/ and studies/ starts: its imports resolve and ``--help`` exits 0.

The scripts are not timed here (speed is never a unit test); this only keeps them runnable when the package
they measure is refactored (bench_end_to_end.py once imported names that had moved).
"""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted([*(ROOT / "benchmarks").glob("*.py"), *(ROOT / "studies").glob("*.py")])


def test_benchmarks_are_found():
    assert len(BENCHMARKS) >= 9 and ROOT / "studies" / "cartpole_ablation.py" in BENCHMARKS


@pytest.mark.parametrize("script", BENCHMARKS, ids=lambda path: f"{path.parent.name}/{path.name}")
def test_benchmark_script_starts(script):
    command = [sys.executable, str(script), "--help"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "usage" in done.stdout.lower()
