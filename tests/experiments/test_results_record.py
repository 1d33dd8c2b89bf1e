"""The results record: every docs table rebuilds exactly from the committed summaries; marl-eval output.

``results_record/<preset>.json`` are the ``summary.json`` files ``sb3-ranch report`` writes. The tests
rebuild the tables of the committed record and compare them with the marked regions of the pages that
show them, and check one cell against the record's own numbers.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from sb3_ranch.experiments.cli import main
from sb3_ranch.experiments.results import read_summary
from sb3_ranch.experiments.run_tables import curves_table, runs_table, success_table
from sb3_ranch.experiments.tables import MARKED_REGION, record_tables, rewrite_marked, summary_tables

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "results_record"
#: pages with tables marked <!-- table:<record>/<table> -->
PAGES = [page for page in [ROOT / "README.md", *ROOT.glob("docs/**/*.md"), RECORD / "README.md"]
         if MARKED_REGION.search(page.read_text(encoding="utf-8"))]  # fmt: skip


def test_every_marked_docs_table_rebuilds_exactly_from_the_record():
    assert PAGES, "no page shows a table of the record"
    tables = record_tables(RECORD)
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        rewritten, names = rewrite_marked(text, tables)
        assert names and rewritten == text, f"{page}: a marked table differs from its rebuild"
    assert main(["tables", "--record", str(RECORD), "--check", *map(str, PAGES)]) == 0


def test_record_files_carry_row_task_seed_budget_metrics_versions_commit():
    for path in sorted(RECORD.glob("*.json")):
        summary = read_summary(path)
        # a few kilobytes per run (metrics and a compact curve): no episodes, models or logs
        assert path.stat().st_size < 10_000 + 4_000 * len(summary["records"]), path.name
        for record in summary["records"]:
            assert {"algorithm", "task", "seed", "n_timesteps", "eval_episodes", "commit", "versions"} <= set(
                record
            )
            assert {"success_rate", "paper_return", "team_return", "path_length", "failures"} <= set(record)
            assert record["algorithm"] in summary["rows"] and record["task"] in summary["tasks"]
            assert record["versions"]["commit"] == record["commit"] and record["commit"]


def test_a_rebuilt_cell_is_the_iqm_of_the_recorded_runs():
    summary = read_summary(RECORD / "smoke.json")
    task = summary["tasks"][0]
    table = summary_tables(summary)[task]
    for row in summary["rows"]:
        runs = [r for r in summary["records"] if r["algorithm"] == row and r["task"] == task]
        # 2 seeds: the IQM trims nothing, it is the mean
        mean = 100.0 * np.mean([r["success_rate"] for r in runs])
        line = next(line for line in table.splitlines() if line.startswith(f"| {row} |"))
        assert line.split("|")[2].strip().startswith(f"{mean:.1f} [")
    assert "Measured with:" in table and summary["records"][0]["commit"] in table


def test_stale_or_unknown_marked_tables(tmp_path):
    tables = {"rec/patrol": "| a |\n|---|\n| 1 |"}
    page = "intro\n<!-- table:rec/patrol -->\nold numbers\n<!-- /table:rec/patrol -->\nafter\n"
    rewritten, names = rewrite_marked(page, tables)
    assert names == ["rec/patrol"]
    assert (
        rewritten
        == "intro\n<!-- table:rec/patrol -->\n| a |\n|---|\n| 1 |\n<!-- /table:rec/patrol -->\nafter\n"
    )
    assert rewrite_marked(rewritten, tables) == (rewritten, names)  # idempotent
    with pytest.raises(ValueError, match="without a record"):
        rewrite_marked("<!-- table:rec/herding -->\n<!-- /table:rec/herding -->", tables)
    # the command: --check fails on a stale page, --write fixes it
    stale = tmp_path / "page.md"
    stale.write_text(
        "<!-- table:smoke/aggregate -->\nold\n<!-- /table:smoke/aggregate -->\n", encoding="utf-8"
    )
    assert main(["tables", "--record", str(RECORD), "--check", str(stale)]) == 1
    assert main(["tables", "--record", str(RECORD), "--write", str(stale)]) == 0
    assert main(["tables", "--record", str(RECORD), "--check", str(stale)]) == 0
    assert "| IDDQN |" in stale.read_text(encoding="utf-8")


def test_report_tables_equal_the_rebuild_from_its_summary(report_dir):
    text = (report_dir / "report.md").read_text(encoding="utf-8")
    tables = summary_tables(read_summary(report_dir / "summary.json"))
    assert set(tables) == {
        "success",
        "success-excerpt",
        "patrol",
        "patrol-extra",
        "tests",
        "aggregate",
        "runs",
        "curves",
    }
    for name, table in tables.items():
        # the runs table is for study grids; the report plots the curves
        assert name in ("runs", "curves") or table in text, name


def test_marl_eval_json_layout(report_dir):
    data = json.loads((report_dir / "marl_eval.json").read_text(encoding="utf-8"))
    runs = data["sb3_ranch"]["patrol"]["IDDQN"]
    assert set(runs) == {"seed_0", "seed_1", "seed_2"}
    seed_0 = runs["seed_0"]
    # the fixture's curve: 3 points at 0, 500 and 1000 timesteps
    assert [seed_0[f"step_{k}"]["step_count"] for k in range(3)] == [0, 500, 1000]
    assert seed_0["step_2"]["return"] == [30.0]  # IDDQN seed 0's team return 30 * 1000 / 1000
    absolute = seed_0["absolute_metrics"]
    assert set(absolute) >= {"return", "paper_return", "success_rate", "path_length"}
    assert len(absolute["success_rate"]) == 1  # one value per evaluation episode


def test_success_table_lists_each_seed_in_order_then_the_mean():
    def run(row, task, seed, success):
        return {"algorithm": row, "task": task, "seed": seed, "success_rate": success, "n_timesteps": 10,
                "eval_episodes": 20, "hparams_file": "zoo_hparams/ddqn.yml" if row == "A" else None,
                "optimizer": "Adam", "commit": "abc"}  # fmt: skip

    records = [run("A", "patrol", 1, 0.5), run("A", "patrol", 0, 0.75), run("B", "patrol", 0, 1.0)]
    records.append(run("A", "herding", 0, 0.2))
    lines = success_table(records, ["A", "B"], ["patrol", "herding"])
    assert lines[:4] == [
        "| Algorithm | patrol | herding |",
        "|---|---|---|",
        "| A | 75 / 50: 62.5 % | 20: 20 % |",  # seed 0 first; a mean that is not whole keeps one decimal
        "| B | 100: 100 % | – |",  # B never ran herding
    ]
    assert lines[-1].startswith("Measured with: A `zoo_hparams/ddqn.yml` with Adam; B scripted")
    assert lines[-1].endswith("commit abc.")
    # a run recorded under a row name whose mechanisms changed since says what it ran
    records[0] = {**records[0], "mechanisms": "the paper's"}
    line = success_table(records, ["A", "B"], ["patrol", "herding"])[-1]
    assert line.startswith("Measured with: A `zoo_hparams/ddqn.yml` with Adam, the paper's; B scripted")
    # a row without runs is named as not run, not as scripted
    line = success_table(records, ["A", "B", "C"], ["patrol", "herding"])[-1]
    assert "; C not run; " in line


def test_runs_table_lists_each_run_with_its_task_metrics_and_curve():
    def run(row, task, seed, success, metrics, curve):
        points = [
            {"timesteps": t, "success_rate": s} for t, s in zip((0.0, 50004.0, 100008.0), curve, strict=True)
        ]
        return {"algorithm": row, "task": task, "seed": seed, "success_rate": success, "n_timesteps": 100_000,
                "eval_episodes": 20, "hparams_file": "zoo_hparams/ddqn.yml", "optimizer": "Adam",
                "commit": "abc", "curve": points, **metrics}  # fmt: skip

    patrol = {"task/waypoints_visited": 5.5, "task/coverage": 5.5 / 6, "task/predators_detected": 1.8,
              "task/predators_total": 2.0, "task/predator_reached_herd": 0.15, "task/distinct_targets": 0.724,
              "task/heading_to_targets": 0.6}  # fmt: skip
    interception = {"task/runaways_turned": 2.0, "task/runaways_total": 3.0, "task/animals_escaped": 0.45}
    records = [
        run("B", "patrol", 100, 0.8, patrol, (0.0, 1 / 3, 2 / 3)),
        run("A", "interception", 100, 0.875, interception, (0.0, 0.0, 1.0)),
        run(
            "A",
            "patrol",
            101,
            0.6,
            {"task/herd_in_pen_fraction": 0.7351, "task/new_metric": 1.23456},
            (0, 0, 0),
        ),
        run("A", "patrol", 100, 0.0, {}, (0.0, 0.6, 0.0)),
    ]
    lines = runs_table(records, ["A", "B"], ["patrol", "interception"])
    assert lines == [
        "| Task | Algorithm | Seed | SR | `distinct_targets` | Task metrics (mean per episode) | "
        "Curve: SR at 0, 50k, 100k |",
        "|---|---|---|---|---|---|---|",
        "| patrol | A | 100 | 0 % | – | – | 0, 60, 0 % |",  # tasks, then rows, then seeds in order
        "| patrol | A | 101 | 60 % | – | 74 % of the herd in the pen, new_metric 1.23 | 0, 0, 0 % |",
        # the waypoints' total from the visited share; heading_to_targets is not a task outcome
        "| patrol | B | 100 | 80 % | 0.72 | 5.5 / 6 waypoints, 1.8 / 2 predators, "
        "15 % predator reached the herd | 0, 33, 67 % |",
        "| interception | A | 100 | 87.5 % | – | 2 / 3 runaways turned, 0.45 escaped | 0, 0, 100 % |",
        "",
        "Measured with: A `zoo_hparams/ddqn.yml` with Adam; B `zoo_hparams/ddqn.yml` with Adam; 100,000 "
        "timesteps per learner run, seeds [100, 101], 20 greedy evaluation episodes per run; commit abc.",
    ]
    # budgets that differ get a column; curves on other points name their own points
    records[0] = {**records[0], "n_timesteps": 200_000, "curve": records[0]["curve"][:2]}
    lines = runs_table(records[:2], ["A", "B"], ["patrol", "interception"])
    assert lines[0].startswith("| Task | Algorithm | Seed | Timesteps | SR |") and lines[0].endswith(
        "| Curve: SR |"
    )
    assert lines[2].endswith("| 200,000 | 80 % | 0.72 | 5.5 / 6 waypoints, 1.8 / 2 predators, 15 % predator "
                             "reached the herd | 0, 33 % at 0, 50k |")  # fmt: skip


def test_curves_table_means_each_point_over_the_seeds():
    def run(row, seed, curve, episodes=5):
        points = [{"timesteps": t, "success_rate": s} for t, s in curve]
        return {"algorithm": row, "task": "patrol", "seed": seed, "n_timesteps": 100_000, "eval_episodes": 20,
                "curve_episodes": episodes, "hparams_file": "zoo_hparams/ddqn.yml", "optimizer": "Adam",
                "commit": "abc", "curve": points}  # fmt: skip

    records = [
        run("A", 1, [(0.0, 0.0), (50004.0, 0.2), (100008.0, 0.6)]),
        run("A", 0, [(0.0, 0.0), (50004.0, 0.4), (100008.0, float("nan"))]),  # a point without a value
        run("B", 0, [(0.0, 0.2), (50004.0, 1.0)]),  # a shorter curve: no value at 100k
        {**run("C", 0, []), "curve": []},  # no curve: no line
    ]
    lines = curves_table(records, ["A", "B", "C"], ["patrol"])
    assert lines[:4] == [
        "| Task | Algorithm | Seeds | 0 | 50k | 100k |",
        "|---|---|---|---|---|---|",
        "| patrol | A | 2 | 0 | 30 | 60 |",
        "| patrol | B | 1 | 20 | 100 | – |",
    ]
    assert lines[4] == "" and lines[5].startswith(
        "Mean greedy success (%) over the seeds at each learning-curve evaluation of 5 episodes. "
        "Measured with:"
    )
    # records written before the curve_episodes field name no episode count
    old = [{k: v for k, v in r.items() if k != "curve_episodes"} for r in records]
    assert "evaluation. Measured with:" in curves_table(old, ["A"], ["patrol"])[-1]
