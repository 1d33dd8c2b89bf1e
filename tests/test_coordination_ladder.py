"""The hint ladder study's tables (studies/coordination_ladder.py): its JSON record rebuilds them exactly,
and the tables in docs/environments.md are the committed record's."""

import math
import re
import sys
from pathlib import Path

import pytest

from sb3_ranch.experiments.results import read_summary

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
    scores, levels = ladder.scores_from_json(RECORD)
    summaries = sorted(ladder.RECORDED_SUMMARIES.glob(ladder.RECORDED_PATTERN))
    assert [path.stem for path in summaries] == [
        "ladder_direction", "ladder_local", "ladder_local_no_share", "ladder_none", "ladder_none_difference",
        "ladder_none_polar", "ladder_none_team_reward", "ladder_paper", "ladder_target",
    ]  # fmt: skip
    records = [record for path in summaries for record in read_summary(path)["records"]]
    provenance = ladder.match_summaries(scores, records)
    # every score but the Follower's is a run of the summaries
    assert set(provenance) == {
        (row, level, task, seed)
        for (row, level, task), per_seed in scores.items()
        if row != ladder.FOLLOWER
        for seed in per_seed
    }
    assert shown.group(1) == ladder.tables(scores, levels, provenance)


def test_provenance_lines_come_from_the_matching_summary_runs():
    scores, levels = hand_made_scores(), ["local", "none"]

    def record(row, task, seed, success, distinct, commit, hparams="zoo_hparams/iddqn.yml"):
        return {"algorithm": row, "task": task, "seed": seed, "success_rate": success,
                "task/distinct_targets": distinct, "n_timesteps": 300_000, "eval_episodes": 20,
                "hparams_file": hparams, "optimizer": "Adam (fused)", "commit": commit}  # fmt: skip

    records = [
        record("IDDQN", "patrol", 200, 0.9, 0.8, "abc"),
        record("IDDQN", "patrol", 201, 1.0, 0.9, "abd"),
        record("Greedy", "patrol", 200, 0.5, 0.5, "abc", hparams=None),
        record("Greedy", "patrol", 201, 0.4, 0.6, "abc", hparams=None),
    ]
    provenance = ladder.match_summaries(scores, records)
    blocks = ladder.tables(scores, levels, provenance).split("\n\n")
    # the patrol table, its line; MADDQN at none has no summary run, the Follower is the script's
    assert blocks[1] == (
        "Measured with: IDDQN `zoo_hparams/iddqn.yml` with Adam (fused); Greedy scripted (nothing trained); "
        "300,000 timesteps per learner run, seeds [200, 201], 20 greedy evaluation episodes per run; "
        "commit abc, abd. Not in the summaries: MADDQN (none). The Follower is played by this script (in no "
        "summary)."
    )
    # a summary run whose numbers are not a score of the ladder is refused
    with pytest.raises(ValueError, match="matches no score"):
        ladder.match_summaries(scores, [record("IDDQN", "patrol", 200, 0.85, 0.8, "abc")])


def test_a_level_run_on_some_tasks_shows_those_tasks_and_no_stratified_p():
    scores = hand_made_scores()
    scores[("MADDQN", "local", "patrol")] = {200: {"success": 0.5, "distinct_targets": 0.7}}
    learners = ladder.tables(scores, ["local"]).split("\n\n")[-1]
    # IDDQN 95 % against MADDQN 50 %: +45 points on patrol, interception and herding not run
    assert "| local | +45 / - / - |" in learners
    assert learners.rstrip().endswith("| - |")


def test_a_grid_adds_its_level_to_the_recorded_ladder(tmp_path):
    """``--from-json`` with ``--level``: the recorded levels and Follower stay, the grid's level follows."""
    import json
    import subprocess

    grid = tmp_path / "grid"
    for row, seed, success in (("MADDQN", 200, 0.85), ("IDDQN", 200, 0.95), ("IDDQN", 201, 0.75)):
        run = grid / "runs" / "interception" / row / f"seed_{seed}"
        run.mkdir(parents=True)
        result = {"spec": {"algorithm": row, "task": "interception", "seed": seed},
                  "summary": {"success_rate": success, "task/distinct_targets": 0.8}}  # fmt: skip
        (run / "result.json").write_text(json.dumps(result), encoding="utf-8")
    out = tmp_path / "ladder.json"
    script = ROOT / "studies" / "coordination_ladder.py"
    args = ["--from-json", str(RECORD), "--level", f"team reward={grid}", "--json", str(out)]
    printed = subprocess.run([sys.executable, str(script), *args], check=True, capture_output=True, text=True)
    scores, levels = ladder.scores_from_json(out)
    recorded, recorded_levels = ladder.scores_from_json(RECORD)
    assert levels == [*recorded_levels, "team reward"]

    def plain(per_key):  # NaN (no distinct_targets) as None, so that equal scores compare equal
        return {key: {seed: {name: None if math.isnan(value) else value for name, value in values.items()}
                      for seed, values in per_seed.items()} for key, per_seed in per_key.items()}  # fmt: skip

    # nothing recorded is lost or changed
    assert plain({key: scores[key] for key in recorded}) == plain(recorded)
    assert scores[("IDDQN", "team reward", "interception")] == {
        200: {"success": 0.95, "distinct_targets": 0.8}, 201: {"success": 0.75, "distinct_targets": 0.8}
    }  # fmt: skip
    assert "| | IDDQN | team reward | 85 % | 95 / 75 | 0.80 |" in printed.stdout
    assert (
        "| team reward | - / +0 / - | - / 1.0000 / - | - |" in printed.stdout
    )  # one task: its p, no stratified p


def test_levels_are_ordered_from_most_help_to_least():
    """Hinted levels added after the entity levels still come first; a variant stays after its base level."""
    given = ["local", "none", "none, team reward", "team reward", "target", "direction", "local, no share"]
    assert ladder.ladder_order(given) == [
        "direction", "target", "local", "local, no share", "none", "none, team reward", "team reward"
    ]  # fmt: skip
