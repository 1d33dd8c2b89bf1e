"""The clone probe's table (studies/clone_probe.py): a record rebuilds it, a probe's line replaces the earlier
one of its task and rule, and docs/tuning/coordination.md shows the committed record's table."""

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import clone_probe  # noqa: E402

RECORD = ROOT / "results_record" / "studies" / "clone_probe.json"
MARKED = re.compile(r"<!-- clone-probe -->\n(.*?)\n<!-- /clone-probe -->", re.S)


def probe(task: str, rule: str, none: float) -> dict:
    return {
        "task": task,
        "rule": rule,
        "samples": 1234,
        "steps": 60,
        "none": none,
        "local": 0.905,
        "commit": "a",
    }


def test_a_record_rebuilds_its_table():
    lines = clone_probe.table([probe("patrol", "greedy", 0.734)]).split("\n")
    assert lines[-1] == "| patrol | Greedy | 1,234 | 73 % | 90 % |"


def test_a_probe_replaces_its_earlier_line_and_keeps_the_others(tmp_path):
    path = tmp_path / "record.json"
    clone_probe.add_to_record(path, probe("patrol", "greedy", 0.5))
    clone_probe.add_to_record(path, probe("interception", "claim", 0.6))
    clone_probe.add_to_record(path, probe("patrol", "greedy", 0.7))
    record = json.loads(path.read_text())
    assert [(p["task"], p["rule"], p["none"]) for p in record] == [
        ("interception", "claim", 0.6),
        ("patrol", "greedy", 0.7),
    ]


def test_the_docs_show_the_committed_records_table():
    shown = MARKED.search((ROOT / "docs" / "tuning" / "coordination.md").read_text(encoding="utf-8"))
    assert shown, "docs/tuning/coordination.md lacks the <!-- clone-probe --> block"
    assert shown.group(1) == clone_probe.table(json.loads(RECORD.read_text(encoding="utf-8")))
