"""The one-seed settings tables (studies/ctde_tuning.py): the choice rule on hand-made records, and the tables
in docs/tuning/ctde.md (the centralised-training rows' tuning) and docs/tuning/coordination.md
(interception's levers) are the committed records'."""

import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import ctde_tuning  # noqa: E402

MARKED = re.compile(r"<!-- ctde-tuning-results -->\n(.*?)\n<!-- /ctde-tuning-results -->", re.S)
LEVERS = re.compile(r"<!-- interception-levers -->\n(.*?)\n<!-- /interception-levers -->", re.S)


def write_record(path: Path, setting: str, runs: list[tuple[str, str, float, float]]) -> Path:
    records = [
        {"algorithm": row, "task": task, "seed": 100, "success_rate": success, "paper_return": ret}
        for row, task, success, ret in runs
    ]
    path.write_text(json.dumps({"preset": f"ctde-tuning-{setting}", "records": records}), encoding="utf-8")
    return path


def test_choice_is_success_then_return_then_the_earlier_setting():
    assert ctde_tuning.choose({"T0": (0.5, 1.0), "T1": (0.6, 0.0)}, ["T0", "T1"]) == "T1"
    assert ctde_tuning.choose({"T0": (0.5, 1.0), "T1": (0.5, 2.0)}, ["T0", "T1"]) == "T1"
    assert ctde_tuning.choose({"T0": (0.5, 1.0), "T2": (0.5, 1.0)}, ["T0", "T2"]) == "T0"


def test_table_shows_every_setting_and_marks_missing_ones(tmp_path):
    t0 = write_record(
        tmp_path / "a.json", "T0", [("VDN", "patrol", 0.55, 3.25), ("QMIX", "patrol", 0.2, 1.0)]
    )
    t1 = write_record(tmp_path / "b.json", "T1", [("VDN", "patrol", 0.7, 2.0)])
    settings = dict(ctde_tuning.read_setting(p) for p in (t0, t1))
    lines = ctde_tuning.table(settings).splitlines()
    assert lines[0] == "| row | task | T0 | T1 | chosen |"
    assert "| QMIX | patrol | 20 % [1.0] | - | T0 |" in lines
    assert "| VDN | patrol | 55 % [3.2] | 70 % [2.0] | T1 |" in lines


def test_a_setting_with_two_seeds_of_one_cell_is_refused(tmp_path):
    path = write_record(tmp_path / "a.json", "T0", [("VDN", "patrol", 0.5, 1.0), ("VDN", "patrol", 0.6, 1.0)])
    with pytest.raises(ValueError, match="more than one run"):
        ctde_tuning.read_setting(path)


def test_the_docs_show_the_committed_records_table():
    shown = MARKED.search((ROOT / "docs" / "tuning" / "ctde.md").read_text(encoding="utf-8"))
    assert shown, "docs/tuning/ctde.md lacks the <!-- ctde-tuning-results --> block"
    records = sorted((ROOT / "results_record" / "ctde_tuning").glob("T*.json"))
    assert records, "no committed tuning records"
    assert shown.group(1) == ctde_tuning.text(records)
    assert shown.group(1).startswith(ctde_tuning.table(dict(ctde_tuning.read_setting(p) for p in records)))


def test_the_coordination_page_shows_the_interception_levers_records_table():
    shown = LEVERS.search((ROOT / "docs" / "tuning" / "coordination.md").read_text(encoding="utf-8"))
    assert shown, "docs/tuning/coordination.md lacks the <!-- interception-levers --> block"
    records = sorted((ROOT / "results_record" / "interception_levers").glob("*.json"))
    assert len(records) >= 2 and shown.group(1) == ctde_tuning.text(records)
    assert "`studies/interception_levers/<setting>.yml`" in shown.group(1)


def test_the_provenance_line_names_files_optimizers_budgets_commits_and_presets(tmp_path):
    def run(row, task, budget, commit):
        return {"algorithm": row, "task": task, "seed": 100, "success_rate": 0.5, "paper_return": 1.0,
                "n_timesteps": budget, "eval_episodes": 20, "hparams_file": f"zoo_hparams/{row.lower()}.yml",
                "optimizer": "Adam", "commit": commit}  # fmt: skip

    paths = []
    for setting, commit in (("T1", "bbb"), ("T0", "aaa")):
        records = [run("VDN", "patrol", 50_000, commit), run("IPPO", "patrol", 150_000, commit)]
        paths.append(tmp_path / f"{setting}.json")
        paths[-1].write_text(json.dumps({"preset": f"ctde-tuning-{setting}", "records": records}))
    lines = ctde_tuning.text(paths).split("\n\n")
    assert lines[0] == ctde_tuning.table(dict(ctde_tuning.read_setting(p) for p in paths))
    assert lines[1] == (
        "Measured with: IPPO `zoo_hparams/ippo.yml` with Adam; VDN `zoo_hparams/vdn.yml` with Adam; 50,000, "
        "150,000 timesteps per learner run, seeds [100], 20 greedy evaluation episodes per run; "
        "commit aaa, bbb. "
        "Settings: the presets ctde-tuning-T0, ctde-tuning-T1 (`studies/ctde_tuning/<setting>.yml`), whose "
        "`hyperparameters` (if any) override the files' keys."
    )
    with pytest.raises(ValueError, match="two records of setting T0"):
        ctde_tuning.text([paths[1], paths[1]])
