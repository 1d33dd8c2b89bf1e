"""``studies/buffer_stats.py`` on real short runs' TensorBoard files: the counters are the buffers' own,
a switched-off mechanism reads zero, a row without the TS buffer has no TS counters, and the record
round-trips through ``--json`` / ``--from-json``."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from sb3_ranch.experiments.runner import resolve_grid, run_grid
from sb3_ranch.experiments.spec import RunSpec

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
import buffer_stats  # noqa: E402

ROWS = ("IDDQN", "IDDQN-no-refresh", "MADDQN")  # the TS buffer, one of its switches off, SB3's buffer
SCRIPT = Path(buffer_stats.__file__)


def _spec(row: str) -> RunSpec:
    return RunSpec(row, "patrol", 0, n_timesteps=3000, eval_episodes=1, curve_episodes=0,
                   env_kwargs={"max_cycles": 50},
                   hyperparameters={"learning_starts": 300, "buffer_size": 1000})  # fmt: skip


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    out = tmp_path_factory.mktemp("buffer_stats")
    run_grid(resolve_grid([_spec(row) for row in ROWS]), out, progress=False)
    return out, buffer_stats.collect(out)


def test_counters_are_the_buffers_own(record):
    _, rec = record
    runs = {run["algorithm"]: run for run in rec["runs"]}
    assert set(runs) == set(ROWS) and rec["rows"] == list(ROWS) and rec["tasks"] == ["patrol"]
    for row in ("IDDQN", "IDDQN-no-refresh"):
        run = runs[row]
        assert run["stored"] == 996  # full: 83 rows of the 12 SB3 envs' transitions (1000 slots)
        assert run["admitted"] - run["evicted"] == run["stored"]
        assert run["sample_age"] > 0
    assert not set(buffer_stats.COUNTERS) & set(runs["MADDQN"])  # SB3's own buffer logs no counters
    assert runs["IDDQN"]["refreshed"] > 0 and runs["IDDQN-no-refresh"]["refreshed"] == 0
    assert runs["IDDQN"]["admitted"] < 3000  # value admission (eq. 4) once the memory was full
    assert runs["MADDQN"]["tau_first"] == runs["MADDQN"]["tau_last"]


def test_table_and_json_round_trip(record, tmp_path):
    out, rec = record
    path = tmp_path / "stats.json"
    printed, again = (
        subprocess.run(
            [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, check=True
        ).stdout
        for args in ([str(out), "--json", str(path)], ["--from-json", str(path)])
    )
    assert printed == again == buffer_stats.table(rec) + "\n"
    lines = [line.split(" | ") for line in printed.splitlines() if line.startswith("| patrol")]
    cells = {line[1]: line for line in lines}
    assert cells["IDDQN-no-refresh"][2:4] == ["1", "996"] and cells["IDDQN-no-refresh"][6] == "0"
    assert cells["MADDQN"][3:8] == ["–"] * 5


def test_bad_input_is_a_clear_error(tmp_path):
    for args in ([], [str(tmp_path)], ["--from-json", str(tmp_path / "missing.json")]):
        run = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)
        assert run.returncode == 2 and "error:" in run.stderr


def test_the_docs_show_the_committed_record():
    root = Path(__file__).resolve().parents[1]
    record = json.loads((root / "results_record/studies/ablations_buffer.json").read_text(encoding="utf-8"))
    page = (root / "docs/experiments.md").read_text(encoding="utf-8")
    block = page.split("<!-- ablations-buffer -->\n", 1)[1].split("\n<!-- /ablations-buffer -->", 1)[0]
    assert block == buffer_stats.table(record)
    iddqn = [run for run in record["runs"] if run["algorithm"] == "IDDQN" and run["task"] == "patrol"]
    assert len(iddqn) == 5 and all(run["admitted"] - run["evicted"] == run["stored"] for run in iddqn)
