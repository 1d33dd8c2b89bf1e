"""The interception anatomy table (studies/interception_anatomy.py): a record rebuilds its table, a rule's
formation is measured on real episodes, and docs/tuning/coordination.md shows the committed record's."""

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import interception_anatomy as anatomy  # noqa: E402

RECORD = ROOT / "results_record" / "studies" / "interception_anatomy.json"
MARKED = re.compile(r"<!-- interception-anatomy -->\n(.*?)\n<!-- /interception-anatomy -->", re.S)


def test_a_record_rebuilds_its_table():
    record = {"rows": [{"label": "Greedy", "success": 0.475, "gap_deg": 343.6, "radius_m": 16.04}]}
    assert anatomy.table(record).split("\n")[-1] == "| Greedy | 48% | 344 deg | 16.0 m |"


def test_labels_name_the_run_or_default_to_its_folder(tmp_path):
    run = tmp_path / "lr=0.001"
    run.mkdir()
    assert anatomy.labelled(f"MADDQN, seed 100={run}") == ("MADDQN, seed 100", run)
    assert anatomy.labelled(str(run)) == (str(run), run)  # a folder with "=" in its name is a folder
    assert anatomy.labelled(f"a=b={run}") == ("a=b", run)


def test_the_formation_of_a_played_rule(monkeypatch):
    monkeypatch.setattr(anatomy, "EPISODES", 1)
    kwargs = {"role_hints": "none", "decision_interval": 5, "reward_mode": "shaped"}
    out = anatomy.play(kwargs, anatomy.RULES["Claim"]("interception").act)
    assert out["success"] == 1.0  # Claim turns every runaway of env seed 7000 (the record: 100 % of 40)
    assert 360.0 / 3 <= out["gap_deg"] <= 360.0 and 0.0 < out["radius_m"] < 60.0  # 3 robots: a gap >= 120


def test_the_docs_show_the_committed_records_table():
    shown = MARKED.search((ROOT / "docs" / "tuning" / "coordination.md").read_text(encoding="utf-8"))
    assert shown, "docs/tuning/coordination.md lacks the <!-- interception-anatomy --> block"
    assert shown.group(1) == anatomy.table(json.loads(RECORD.read_text(encoding="utf-8")))
