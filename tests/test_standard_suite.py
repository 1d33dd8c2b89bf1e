"""The standard suite's pure parts (studies/standard_suite.py): rl_zoo3 values read from the installed
package and resolved once per run, and the table's statistics on hand-made results."""

import math
import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
import _suite_tables as tables  # noqa: E402
import standard_suite as suite  # noqa: E402


def test_zoo_entry_is_read_from_rl_zoo3_with_policy_kwargs_parsed():
    entry = suite.zoo_dqn_entry("CartPole-v1")
    assert entry["policy_kwargs"] == {"net_arch": [256, 256]}
    assert entry["n_timesteps"] == 50_000 and entry["train_freq"] == 256 and "tau" not in entry


@pytest.mark.parametrize("text", ["__import__('os').system('true')", "dict(1)", "dict(a=len([]))"])
def test_policy_kwargs_strings_are_literals_only(text):
    with pytest.raises(ValueError):
        suite._literal_dict_call(text)


def test_rows_share_dqns_general_values_and_differ_by_their_overrides():
    study = suite.Study.read()
    ddqn = suite.make_spec(study, "CartPole-v1", "DDQN", 100, "tuning")
    iddqn = suite.make_spec(study, "CartPole-v1", "IDDQN", 100, "tuning")
    drop_in = suite.make_spec(study, "CartPole-v1", "IDDQN-class-tau", 100, "tuning")
    assert ddqn.hyperparams == iddqn.hyperparams and iddqn.hyperparams["tau"] == 1.0  # SB3 DQN's default
    assert drop_in.hyperparams == {**iddqn.hyperparams, "tau": 0.01}  # IDDQN's own class default
    assert ddqn.n_timesteps == 50_000 and ddqn.threshold == 475
    paper = suite.make_spec(study, "CartPole-v1", "IDDQN-paper-mechanisms", 100, "tuning")
    paper_kwargs = paper.hyperparams["replay_buffer_kwargs"]  # what differs from the class, written out
    assert paper_kwargs["admit_all_until_full"] is False and paper_kwargs["use_value_eviction"] is True
    no_admission = suite.make_spec(study, "CartPole-v1", "IDDQN-no-value-admission", 100, "tuning")
    assert no_admission.hyperparams["replay_buffer_kwargs"] == {**paper_kwargs, "use_value_admission": False}
    assert "replay_buffer_kwargs" not in iddqn.hyperparams  # the class's own mechanism defaults


def test_resume_refuses_a_run_stored_under_other_class_defaults(tmp_path):
    study = suite.Study.read()
    spec = suite.make_spec(study, "CartPole-v1", "IDDQN", 100, "tuning")
    path = tmp_path / spec.path
    path.parent.mkdir(parents=True)
    stored = {"spec": suite.asdict(spec), "final_return": 500.0}
    changed = {**suite.class_defaults(spec), "use_value_eviction": True}
    path.write_text(suite.json.dumps({**stored, "class_defaults": changed}))
    with pytest.raises(SystemExit, match="class defaults"):
        suite.run_and_store(spec, str(tmp_path))  # refused before any training
    path.write_text(suite.json.dumps({**stored, "class_defaults": suite.class_defaults(spec)}))
    assert suite.run_and_store(spec, str(tmp_path))["final_return"] == 500.0  # today's defaults: reused
    assert suite.class_defaults(suite.make_spec(study, "CartPole-v1", "DQN", 100, "tuning")) == {}
    paper = suite.make_spec(study, "CartPole-v1", "IDDQN-paper-mechanisms", 100, "tuning")
    assert suite.class_defaults(paper) == {}  # every option written out: no class default to depend on


def test_table_reports_iqm_solve_rate_and_median_time_to_threshold():
    def result(row, seed, final, reached):
        spec = {"task": "CartPole-v1", "row": row, "seed": seed, "n_timesteps": 50_000}
        return {
            "spec": spec,
            "final_return": final,
            "solved": final >= 475,
            "timesteps_to_threshold": reached,
        }

    results = [
        result("A", s, f, t)
        for s, f, t in [(0, 10, math.inf), (1, 500, 20e3), (2, 500, 30e3), (3, 20, math.inf)]
    ]
    results += [result("DDQN", s, 500, 10e3) for s in range(4)]
    lines = tables.table(results, "DDQN").splitlines()
    row_a = next(line for line in lines if "| A |" in line)
    # IQM of [10, 20, 500, 500] = mean of the middle two = 260; 2 of 4 solved; median of [20k, 30k, inf, inf]
    assert "| 260.0 [" in row_a and "| 2/4 |" in row_a and "| >budget |" in row_a
    assert "| 10k |" in next(line for line in lines if "| DDQN |" in line)


def test_a_record_rebuilds_the_same_table(tmp_path):
    def result(row, seed, final, reached):
        spec = {"task": "MountainCar-v0", "row": row, "seed": seed, "n_timesteps": 120_000}
        return {
            "spec": spec,
            "final_return": final,
            "solved": final >= -110,
            "timesteps_to_threshold": reached,
        }

    results = [result("DDQN", s, -100 - s, 90e3 + s) for s in range(3)]
    results += [result("IDDQN", s, -200 + 40 * s, math.inf) for s in (2, 0, 1)]
    record = tmp_path / "record.json"
    suite.write_record(results, record)
    rebuilt = suite.read_record(record)
    assert [(r["spec"]["row"], r["spec"]["seed"]) for r in rebuilt][:4] == [
        ("DDQN", 0), ("DDQN", 1), ("DDQN", 2), ("IDDQN", 0)
    ]  # fmt: skip
    assert tables.table(rebuilt, "DDQN") == tables.table(results, "DDQN")
    assert "| >budget |" in tables.table(rebuilt, "DDQN")  # inf survives the JSON round trip


def test_diagnosis_table_averages_the_replay_figures_over_seeds():
    def result(row, seed, replay, tau):
        spec = {"task": "CartPole-v1", "row": row, "seed": seed, "n_timesteps": 50_000}
        return {"spec": spec, "final_return": 100.0 * (seed + 1), "replay": replay, "tau_final": tau}

    results = [
        result("IDDQN", 0, {"er_size": 30_000, "replay_ratio": 40.0, "terminal_kept": 0.8}, 0.7),
        result("IDDQN", 1, {"er_size": 40_000, "replay_ratio": 50.0, "terminal_kept": 1.0}, 0.9),
        result("DDQN", 0, {"er_size": 50_000, "er_terminal_share": 0.01}, 1.0),
    ]
    lines = tables.diagnosis_table(results).splitlines()

    def cells(line: str) -> list[str]:
        return [cell.strip() for cell in line.strip("|").split("|")]

    iddqn = cells(next(line for line in lines if "| IDDQN |" in line))
    ddqn = cells(next(line for line in lines if "| DDQN |" in line))
    header = cells(lines[0])
    column = {
        name: header.index(name) for name in ("ER size", "terminal kept", "replay ratio", "tau at the end")
    }
    assert iddqn[3] == "150.0" and iddqn[column["ER size"]] == "35,000"  # mean final return, mean ER size
    assert iddqn[column["replay ratio"]] == "45" and iddqn[column["terminal kept"]] == "0.9"
    assert iddqn[column["tau at the end"]].startswith("0.8")
    assert ddqn[column["replay ratio"]] == "-"  # no probe figure: shown as missing, not as zero


def _curve_result(row, seed, curve):
    spec = {"task": "CartPole-v1", "row": row, "seed": seed, "threshold": 475}
    return {"spec": spec, "curve": curve}


def test_curve_data_stacks_each_cells_seeds_in_seed_order():
    results = [
        _curve_result("A", 1, [[5000, 30.0], [10000, 40.0]]),
        _curve_result("A", 0, [[5000, 10.0], [10000, 20.0]]),
    ]
    steps, values = tables.curve_data(results)["A"]["CartPole-v1"]
    assert steps.tolist() == [5000, 10000] and values.tolist() == [[10.0, 20.0], [30.0, 40.0]]


def test_curve_data_rejects_runs_with_other_evaluation_points():
    results = [_curve_result("A", 0, [[5000, 1.0]]), _curve_result("A", 1, [[4000, 1.0]])]
    with pytest.raises(ValueError, match="different evaluation points"):
        tables.curve_data(results)


def test_write_figure_draws_a_png_and_nothing_without_a_path(tmp_path):
    results = [_curve_result("A", s, [[5000, 10.0 * s], [10000, 500.0]]) for s in range(2)]
    tables.write_figure(results, None)
    assert not list(tmp_path.iterdir())
    tables.write_figure(results, tmp_path / "suite.png")
    assert (tmp_path / "suite.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("block", "record"), [("suite-tables", "suite_report.json"), ("suite-tuning-tables", "suite_tuning.json")]
)
def test_the_docs_show_the_committed_records_tables(block, record):
    root = Path(__file__).resolve().parents[1]
    page = (root / "docs" / "replay_buffer.md").read_text(encoding="utf-8")
    shown = re.search(rf"<!-- {block} -->\n(.*?)\n<!-- /{block} -->", page, re.S)
    assert shown, f"docs/replay_buffer.md lacks the <!-- {block} --> block"
    recorded = suite.read_record(root / "results_record" / "studies" / record)
    assert shown.group(1) == tables.tables_text(recorded, suite.Study.read().reference_row)


def test_measured_with_reads_class_optimizer_budget_seeds_and_commits_from_the_records():
    def result(row, algo, task, seed, budget, commit, policy_kwargs):
        hyperparams = {"learning_rate": 1e-3, "policy_kwargs": policy_kwargs}
        spec = {"task": task, "row": row, "seed": seed, "algo": algo, "n_timesteps": budget,
                "eval_episodes": 20, "hyperparams": hyperparams}  # fmt: skip
        return {"spec": spec, "final_return": 1.0, "solved": False, "timesteps_to_threshold": math.inf,
                "replay": {}, "tau_final": 1.0, "commit": commit}  # fmt: skip

    rmsprop = {"optimizer_class": "rmsprop"}
    results = [
        result("IDDQN", "IDDQN", "CartPole-v1", 1, 50_000, "abc", {"net_arch": [64]}),
        result("DDQN", "DDQN", "MountainCar-v0", 0, 120_000, "abd-dirty", rmsprop),
        result("DDQN", "DDQN", "CartPole-v1", 0, 50_000, "abc", {}),
    ]
    line = tables.measured_with(results)
    assert line == (
        "Measured with: rl_zoo3's `hyperparams/dqn.yml` entry of each task plus the row's overrides in "
        "`studies/standard_suite.yml` (resolved in each run's `spec.hyperparams`); "
        "class DDQN with Adam: rows DDQN; class DDQN with RMSprop: rows DDQN; "
        "class IDDQN with Adam: rows IDDQN; "
        "50,000 (CartPole-v1), 120,000 (MountainCar-v0) timesteps per run, seeds [0, 1], "
        "20 greedy evaluation episodes per run; commit abc, abd-dirty."
    )
    text = tables.tables_text(results, "DDQN").split("\n\n")
    assert len(text) == 4 and text[1] == text[3] == line  # under the results and under the diagnosis table
