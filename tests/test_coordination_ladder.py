"""The hint ladder study's tables (studies/coordination_ladder.py): its JSON record rebuilds them exactly,
and the tables in docs/environments.md are the committed record's."""

import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import coordination_ladder as ladder  # noqa: E402

RECORD = ROOT / "results_record" / "studies" / "ladder.json"
MARKED = re.compile(r"<!-- ladder-tables -->\n(.*?)\n<!-- /ladder-tables -->", re.S)


def hand_made_scores() -> dict:
    def seeds(*pairs):
        return {200 + i: {"success": s, "distinct_targets": d} for i, (s, d) in enumerate(pairs)}

    return {
        ("Follower", "direction", "patrol"): seeds((1.0, math.nan), (1.0, math.nan)),
        ("IDDQN", "local", "patrol"): seeds((0.9, 0.8), (1.0, 0.9)),
        ("MADDQN", "none", "patrol"): seeds((0.0, 0.7), (0.1, 0.6)),
        ("Greedy", "none", "patrol"): seeds((0.5, 0.5), (0.4, 0.6)),
    }


def test_the_json_record_rebuilds_the_same_tables(tmp_path):
    scores, levels = hand_made_scores(), ["local", "none"]
    path = tmp_path / "ladder.json"
    ladder.write_json(scores, levels, path)
    rebuilt, rebuilt_levels = ladder.scores_from_json(path)
    assert rebuilt_levels == levels
    assert ladder.tables(rebuilt, rebuilt_levels) == ladder.tables(scores, levels)
    patrol = ladder.tables(rebuilt, rebuilt_levels).split("\n\n")[0]
    assert "| | IDDQN | local | 95 % | 90 / 100 | 0.85 | +50 points |" in patrol
    assert "| | Follower | direction | 100 % | 100 / 100 | - | - | - |" in patrol  # NaN survives as "-"


def test_the_docs_show_the_committed_records_tables():
    shown = MARKED.search((ROOT / "docs" / "environments.md").read_text(encoding="utf-8"))
    assert shown, "docs/environments.md lacks the <!-- ladder-tables --> block"
    assert shown.group(1) == ladder.tables(*ladder.scores_from_json(RECORD))


def test_a_level_run_on_some_tasks_shows_those_tasks_and_no_stratified_p():
    scores = hand_made_scores()
    scores[("MADDQN", "local", "patrol")] = {200: {"success": 0.5, "distinct_targets": 0.7}}
    learners = ladder.tables(scores, ["local"]).split("\n\n")[-1]
    # IDDQN 95 % against MADDQN 50 %: +45 points on patrol, interception and herding not run
    assert "| local | +45 / - / - |" in learners
    assert learners.rstrip().endswith("| - |")
