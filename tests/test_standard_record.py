"""The `standard` preset's tables from the recorded grids (studies/standard_record.py): each run taken once
from its source record under its preset row name, checked against the preset's run specs, and the docs
block equal to what the records give."""

import json
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import docs_tables  # noqa: E402
import standard_record  # noqa: E402


def test_the_docs_block_is_the_table_of_the_recorded_runs():
    page = (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8")
    assert docs_tables.rebuild(page, "standard-tables", standard_record.tables()) == page


def test_every_run_is_one_of_the_presets_under_its_row_name():
    summary = standard_record.summary()
    expected = standard_record.expected_runs()
    keys = [(r["algorithm"], r["task"], r["seed"]) for r in summary["records"]]
    assert len(keys) == len(set(keys)) and set(keys) <= set(expected)
    sourced = sum(len(tasks) for tasks in standard_record.SOURCES.values())
    assert len(keys) == 5 * sourced  # five report seeds per sourced (row, task)
    # IDDQN's runs ran under another row name and are shown as IDDQN
    iddqn = [r for r in summary["records"] if r["algorithm"] == "IDDQN"]
    assert len(iddqn) == 15 and all(r["hparams_file"] == "zoo_hparams/iddqn.yml" for r in iddqn)
    assert summary["rows"][:2] == ["IDDQN", "MADDQN"] and summary["tasks"] == list(standard_record.TASKS)


def _copied_records(tmp_path: Path) -> Path:
    folder = tmp_path / "records"
    shutil.copytree(standard_record.RECORDS, folder, ignore=shutil.ignore_patterns("studies", "benchmarks"))
    return folder


def _edit(folder: Path, name: str, change) -> None:
    path = folder / f"{name}.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    change(data["records"])
    path.write_text(json.dumps(data), encoding="utf-8")


def test_a_source_run_of_another_budget_is_refused(tmp_path):
    folder = _copied_records(tmp_path)

    def halve_one_budget(records):
        run = next(r for r in records if r["task"] == "interception")
        run["n_timesteps"] //= 2

    _edit(folder, "candidate_default_levels", halve_one_budget)
    with pytest.raises(ValueError, match=r"IDDQN on interception seed \d+ ran \(300000, 20\)"):
        standard_record.summary(folder)


def test_a_source_missing_a_seed_is_refused(tmp_path):
    folder = _copied_records(tmp_path)

    def drop_seed_204(records):
        records[:] = [r for r in records if not (r["algorithm"] == "Claim" and r["seed"] == 204)]

    _edit(folder, "ctde_report_interception", drop_seed_204)
    with pytest.raises(ValueError, match=r"Claim on interception has seeds \[200, 201, 202, 203\]"):
        standard_record.summary(folder)
