"""The scripted rows' success tables (benchmarks/heuristic_success.py): a ``--json`` record rebuilds its
table exactly, a played row fills the record, and docs/environments.md shows the committed records' tables."""

import argparse
import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import heuristic_success as hs  # noqa: E402

RECORDS = ROOT / "results_record" / "heuristic_success"
MARKED = re.compile(r"<!-- heuristic-success:(\w+) -->\n(.*?)\n<!-- /heuristic-success:\1 -->", re.S)


def hand_made_record() -> dict:
    row = {
        "task": "patrol",
        "policy": "greedy (none)",
        "episodes": 4,
        "successes": 1,
        "completion_time": 60.04,
        "path_per_robot": 120.0,
        "team_return": -3.25,
        "distinct_targets": 0.5,
        "heading_to_targets": None,
    }
    settings = {"episodes": 4, "seed": 7000, "actions": "discrete", "tuned": False, "role_hints": "none"}
    return {"settings": {**settings, "commit": "abc"}, "rows": [row]}


def test_a_record_rebuilds_its_table_line_by_line():
    lines = hs.table(hand_made_record()).split("\n")
    assert lines[2] == "| patrol | greedy (none) | 1/4 = 25% | [5%, 70%] | 60.0 | 120.0 | -3.2 | 0.50 | - |"
    assert lines[-1] == (
        "Measured with: 4 episodes per row, env seeds 7000-7003, discrete actions, the env's defaults, "
        "greedy / claim at role_hints=none; commit abc."
    )


def test_a_played_row_fills_the_record_and_survives_json():
    args = argparse.Namespace(
        episodes=1,
        seed=5,
        continuous=False,
        tuned=True,
        role_hints="none",
        tasks=["interception"],
        rows=["claim"],
    )
    record = hs.measure(args)
    (row,) = record["rows"]
    assert row["task"] == "interception" and row["policy"] == "claim (none)" and row["episodes"] == 1
    assert row["team_return"] is not None
    assert (row["completion_time"] is None) == (row["successes"] == 0)  # TCT over successful episodes only
    assert record["settings"]["env_kwargs"] == {"interception": hs.tuned_kwargs("interception")}
    assert "interception obs_agent_id=True" in hs.table(record) and "decision_interval=5" in hs.table(record)
    assert hs.table(json.loads(json.dumps(record))) == hs.table(record)


def test_wilson_interval_of_known_cases():
    assert hs.wilson(0, 0) == (0.0, 1.0)
    low, high = hs.wilson(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4) and high == pytest.approx(0.7634, abs=1e-4)


def test_the_docs_show_the_committed_records_tables():
    shown = dict(MARKED.findall((ROOT / "docs" / "environments.md").read_text(encoding="utf-8")))
    recorded = {path.stem: path for path in RECORDS.glob("*.json")}
    assert set(shown) == set(recorded) and shown, "every record has its marked block in docs/environments.md"
    for name, path in recorded.items():
        assert shown[name] == hs.table(json.loads(path.read_text(encoding="utf-8"))), name
