"""The grid runner: smoke comparison end to end, resume, --jobs 2, Ray, Ctrl-C during train and compare."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from stable_baselines3 import DQN

from sb3_ranch.experiments import runner
from sb3_ranch.experiments.cli import main
from sb3_ranch.experiments.paper import PAPER, paper_value
from sb3_ranch.experiments.presets import grid_specs, load_preset, robots_per_timestep
from sb3_ranch.experiments.results import load_finished, result_path
from sb3_ranch.experiments.runner import resolve_grid, run_grid
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.tasks import TASKS

SMOKE = load_preset("smoke")
CLI = [sys.executable, "-m", "sb3_ranch.experiments.cli"]


def _task_rows(text: str, task: str) -> list[str]:
    section = text.split(f"### {task}\n\n", 1)[1].split("\n\n", 1)[0]
    return [line.split("|")[1].strip() for line in section.splitlines()[2:]]


def _task_lines(text: str, task: str) -> dict[str, str]:
    """Row label -> line of the task's results table."""
    section = text.split(f"### {task}\n\n", 1)[1].split("\n\n", 1)[0]
    return {line.split("|")[1].strip(): line for line in section.splitlines()[2:]}


# The expensive grids run once per test (not in module fixtures, which pytest-xdist would rebuild on
# every worker that runs one of their tests).
def test_smoke_compare_writes_the_whole_report_and_resumes(tmp_path, monkeypatch):
    smoke_dir = tmp_path / "smoke"
    assert (
        main(["compare", "--preset", "smoke", "--out", str(smoke_dir), "--jobs", "2", "--no-progress"]) == 0
    )
    specs = grid_specs(SMOKE)
    assert len(specs) == len(SMOKE.algorithms) * 3 * len(SMOKE.seeds) == 42
    results = [json.loads(result_path(smoke_dir, spec).read_text()) for spec in specs]
    for spec, result in zip(specs, results, strict=True):
        summary = result["summary"]
        assert result["spec"] == spec.to_dict()
        successes = [episode["success"] for episode in result["episodes"]]
        assert len(successes) == summary["n_episodes"] == SMOKE.eval_episodes
        assert summary["success_rate"] == pytest.approx(np.mean(successes))  # the episodes' own outcomes
        assert np.isfinite(summary["team_return"])
        assert np.isfinite(summary["paper_return"])
        # path length over successful episodes; the failed ones apart
        assert summary["failures"] == pytest.approx(SMOKE.eval_episodes * (1.0 - summary["success_rate"]))
        assert summary["path_length" if summary["failures"] == 0 else "path_length_failed"] >= 0.0
        trajectory = np.array(result["trajectories"][0])
        assert trajectory.shape == (result["episodes"][0]["length"] + 1, 3, 2)
        assert np.array(result["herds"][0]).shape == (2, 20, 2)  # the herd (20 animals) at start and end
        if spec.algorithm != "Heuristic":  # a learning curve: before training, every eval_freq, at the end
            assert [p["timesteps"] for p in result["curve"]] == [0.0, 225.0, 450.0]
            assert (smoke_dir / "runs" / spec.run_id / "model.zip").is_file()
    text = (smoke_dir / "report.md").read_text()
    for task in SMOKE.tasks:
        assert _task_rows(text, task) == list(SMOKE.algorithms)
    for task in SMOKE.tasks:  # each row's paper SR cell holds that row's number of the paper
        lines = _task_lines(text, task)
        for row in set(lines) & set(PAPER["success_rate"]):
            assert f"| {paper_value('success_rate', row, task):.1f} |" in lines[row], (task, row)
    assert all(f"| {row} |" in text for row in PAPER["success_rate"])
    # IDDQN vs 5 rows x 10 metrics (SR, paper-term return, TCT, PL, training-reward return, failures, PL of
    # failed episodes, collisions, timesteps to 80 %, heading change)
    tests_section = text.split("## Statistics: IDDQN against each row", 1)[1].split("\n## ", 1)[0]
    assert tests_section.count("| patrol | ") == (len(SMOKE.algorithms) - 1) * 10
    schedule = text.split("## Target network schedule", 1)[1].split("\n## ", 1)[0]
    assert "| patrol | IDDQN |" in schedule and "| patrol | ISTD3 |" not in schedule  # TD3 logs no tau
    assert "Timesteps to 80 % SR" in text and "Heading change (rad/m)" in text
    assert "success_curves.png" in text
    for name in (
        "reward_curves",
        "success_rate",
        "path_length_tct",
        *(f"trajectories_{t}" for t in SMOKE.tasks),
    ):
        assert (smoke_dir / "figures" / f"{name}.png").stat().st_size > 10_000
    assert len((smoke_dir / "results.csv").read_text().splitlines()) == 43
    tensorboard_runs = sorted(p.name for p in (smoke_dir / "tensorboard").iterdir())
    assert len(tensorboard_runs) == 36 and "herding_MATD3_seed1_1" in tensorboard_runs
    _check_rerun_skips_finished_runs_and_redoes_missing_ones(smoke_dir, monkeypatch)


def _check_rerun_skips_finished_runs_and_redoes_missing_ones(smoke_dir, monkeypatch):
    specs = grid_specs(SMOKE)
    runs = resolve_grid(specs)
    calls = []
    real_execute = runner.execute_run
    monkeypatch.setattr(
        runner,
        "execute_run",
        lambda run, out, options: calls.append(run.spec) or real_execute(run, out, options),
    )
    assert run_grid(runs, smoke_dir, progress=False)[0] == json.loads(
        result_path(smoke_dir, specs[0]).read_text()
    )
    assert calls == []
    missing = next(spec for spec in specs if spec.algorithm == "Heuristic")
    result_path(smoke_dir, missing).unlink()
    run_grid(runs, smoke_dir, progress=False)
    assert calls == [missing] and result_path(smoke_dir, missing).is_file()
    # A changed spec (here more evaluation episodes) is not a finished run.
    changed = RunSpec(**{**missing.to_dict(), "eval_episodes": 3})
    assert load_finished(smoke_dir, resolve_run(changed)) is None


def _mini_specs():
    return [
        RunSpec(
            "MADQN",
            "patrol",
            seed,
            n_timesteps=300,
            eval_episodes=2,
            env_kwargs={"max_cycles": 30},
            hyperparameters={"learning_starts": 60},
        )
        for seed in (0, 1)
    ] + [
        RunSpec("Heuristic", "herding", seed, n_timesteps=1, eval_episodes=2, env_kwargs={"max_cycles": 30})
        for seed in (0, 1)
    ]


def _summaries(results):
    return [(r["run_id"], r["summary"], r["episodes"]) for r in results]


def test_jobs_2_and_ray_give_the_serial_results(tmp_path):
    runs = resolve_grid(_mini_specs())
    serial = run_grid(runs, tmp_path / "serial", jobs=1, progress=False)
    parallel = run_grid(runs, tmp_path / "jobs2", jobs=2, progress=False)
    assert _summaries(parallel) == _summaries(serial)
    pytest.importorskip("ray", reason="the ray extra is not installed (pip install -e '.[ray]')")
    on_ray = run_grid(runs, tmp_path / "ray", jobs=2, backend="ray", progress=False)  # local instance
    assert _summaries(on_ray) == _summaries(serial)


def test_grid_arguments_are_validated(tmp_path):
    with pytest.raises(ValueError, match="backend"):
        run_grid([], tmp_path, backend="slurm")
    with pytest.raises(ValueError, match="jobs"):
        run_grid([], tmp_path, jobs=0)
    with pytest.raises(ValueError, match="address"):
        run_grid([], tmp_path, address="ray://host:10001")


def _tiny_preset(tmp_path, **fields):
    """A preset file of MADQN on patrol with tiny episodes; ``fields`` override any key."""
    preset = {
        "name": "tiny",
        "algorithms": ["MADQN"],
        "tasks": ["patrol"],
        "eval_episodes": 1,
        "env_kwargs": {"max_cycles": 50},
        "hyperparameters": {"*": {"learning_starts": 90}},
        **fields,
    }
    path = tmp_path / "tiny.yml"
    path.write_text(yaml.safe_dump(preset))
    return path


def _start(args, cwd, own_process_group=False):
    """A CLI subprocess that turns SIGINT into KeyboardInterrupt (even if our own parent ignores SIGINT)."""
    return subprocess.Popen(
        [*CLI, *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=own_process_group,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )


def _wait_for(predicate, timeout=240.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out waiting for the subprocess"
        time.sleep(0.2)


def test_ctrl_c_during_train_leaves_a_usable_checkpoint(tmp_path):
    out = tmp_path / "out"
    proc = _start(
        [
            "train",
            "--algo",
            "MADQN",
            "--task",
            "patrol",
            "--timesteps",
            "1e7",
            "--out",
            str(out),
            "--env-kwarg",
            "max_cycles=50",
            "--checkpoint-freq",
            "300",
        ],
        tmp_path,
    )
    run_dir = out / "runs" / "patrol" / "MADQN" / "seed_0"
    _wait_for(lambda: list(run_dir.glob("checkpoints/step_*/manifest.json")) or proc.poll() is not None)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
    newest = max(run_dir.glob("checkpoints/step_*"), key=lambda path: int(path.name.split("_")[1]))
    assert str(newest) in stderr  # the message names the checkpoint the rerun resumes from
    model = DQN.load(newest / "model.zip")
    assert model.num_timesteps >= 300 and newest.name == f"step_{model.num_timesteps}"
    model.load_replay_buffer(newest / "replay_buffer.pkl")  # training can go on from here
    assert model.replay_buffer.size() * model.n_envs >= 300 - model.n_envs
    from sb3_ranch.envs import make_vec_env
    from sb3_ranch.experiments.hparams import load_entry

    env_kwargs = {**load_entry("dqn", "RanchPatrol-v0").env_kwargs, "max_cycles": 50}
    actions, _ = model.predict(make_vec_env("patrol", seed=0, **env_kwargs).reset(), deterministic=True)
    assert actions.shape == (3,) and model.action_space.contains(int(actions[0]))
    assert not (run_dir / "result.json").exists()  # an interrupted run has no result


def test_interrupted_compare_resumes(tmp_path):
    preset_file = _tiny_preset(tmp_path, seeds=6, n_timesteps=900)
    out = tmp_path / "out"
    args = ["compare", "--preset", str(preset_file), "--out", str(out), "--no-report"]
    proc = _start(args, tmp_path)
    _wait_for(lambda: any(out.glob("runs/*/*/*/result.json")) or proc.poll() is not None)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    finished = {p: p.read_text() for p in out.glob("runs/*/*/*/result.json")}
    assert finished  # the interrupt came after the first result (what the wait above waited for)
    assert all(json.loads(text)["summary"]["n_episodes"] == 1 for text in finished.values())  # whole records
    assert not list(out.glob("runs/**/.result.json.*"))  # no half-written temporary file left
    rerun = subprocess.run([*CLI, *args, "--no-progress"], capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    assert {p: p.read_text() for p in finished} == finished  # finished runs were not redone
    assert len(list(out.glob("runs/*/*/*/result.json"))) == 6


def test_shipped_presets():
    assert set(SMOKE.algorithms) >= {"IDDQN", "MADDQN", "ISTD3", "MATD3", "MADQN", "PER-DDQN", "Heuristic"}
    assert set(SMOKE.tasks) == set(TASKS)  # the smoke grid touches every task
    standard, paper = load_preset("standard"), load_preset("paper")
    assert len(standard.seeds) >= 5 and set(standard.algorithms) >= set(SMOKE.algorithms)
    assert {"VDN", "QMIX", "IPPO", "MAPPO", "Greedy", "Claim"} <= set(standard.algorithms)
    assert not set(standard.seeds) & {100, 101}  # tuning seeds are never reported
    assert paper.n_timesteps == 10**4 * 500 * 3 and paper.env_kwargs["max_cycles"] == 500
    ablations, quick = load_preset("ablations"), load_preset("quick")
    assert len(ablations.algorithms) == 8 and all(row.startswith("IDDQN") for row in ablations.algorithms)
    # the ablations run at 300k (interception's files and the standard grid train 600k)
    assert [ablations.budget(task) for task in TASKS] == [300_000] * 3
    assert [standard.budget(task) for task in TASKS] == [300_000, 600_000, 300_000]
    assert {"IDDQN", "MADDQN"} <= set(quick.algorithms) and quick.tasks == SMOKE.tasks
    variants = load_preset("variants")
    assert {"IDDQN", "MADDQN", "PER-DDQN"} <= set(variants.algorithms) and variants.tasks == SMOKE.tasks
    iddqn_runs = [spec for spec in grid_specs(variants) if spec.algorithm == "IDDQN"]
    assert iddqn_runs and all(spec in grid_specs(ablations) for spec in iddqn_runs)  # reusable, equal specs
    for preset in (SMOKE, quick, standard, paper, ablations, variants):  # hyperparameters validate
        resolve_grid(grid_specs(preset)[: len(preset.algorithms) * len(preset.tasks)])  # raises if one fails


STUDY_PRESETS = sorted(
    path
    for path in (Path(__file__).parents[2] / "studies").rglob("*.yml")
    if "algorithms" in (yaml.safe_load(path.read_text(encoding="utf-8")) or {})
)


@pytest.mark.parametrize("path", STUDY_PRESETS, ids=lambda path: path.stem)
def test_every_study_preset_loads_and_its_runs_resolve(path):
    preset = load_preset(path)
    assert not set(preset.seeds) & set(range(200, 205)) or not set(preset.seeds) & {100, 101}  # never both
    resolve_grid(grid_specs(preset)[: len(preset.algorithms) * len(preset.tasks)])  # raises if one fails


def test_joint_rows_of_a_preset_train_the_same_game_steps():
    paper = {(spec.algorithm, spec.task): spec for spec in grid_specs(load_preset("paper")) if spec.seed == 0}
    for task in TASKS:
        matd3, maddqn = paper["MATD3", task], paper["MADDQN", task]  # joint vs robot transitions
        assert matd3.n_timesteps * 3 == maddqn.n_timesteps == 15_000_000
        assert matd3.eval_freq * 3 == maddqn.eval_freq and matd3.checkpoint_freq * 3 == maddqn.checkpoint_freq
    assert robots_per_timestep("VDN", "herding", {"n_robots": 4}) == 4  # the preset's robots win
    assert robots_per_timestep("MAPPO", "herding", {}) == robots_per_timestep("Heuristic", "patrol", {}) == 1


def test_a_per_task_budget_reaches_each_tasks_runs(tmp_path):
    def preset(budgets: str) -> str:
        path = tmp_path / "budgets.yml"
        path.write_text(
            "name: x\nalgorithms: [MADDQN, VDN]\ntasks: [patrol, interception]\nseeds: 1\n"
            f"n_timesteps: {budgets}\neval_episodes: 1\neval_freq: 3000\n"
        )
        return load_preset(path)

    grid = preset("{patrol: 300000, interception: 6.0e+5}")
    budgets = {(spec.algorithm, spec.task): spec.n_timesteps for spec in grid_specs(grid)}
    # robot transitions; the joint row VDN trains the same game steps (3 robots)
    assert budgets == {("MADDQN", "patrol"): 300_000, ("VDN", "patrol"): 100_000,
                       ("MADDQN", "interception"): 600_000, ("VDN", "interception"): 200_000}  # fmt: skip
    assert grid.budget("interception") == 600_000 and grid.to_dict()["n_timesteps"]["patrol"] == 300_000
    with pytest.raises(ValueError, match=r"has no budget for 'herding'"):
        grid.budget("herding")
    with pytest.raises(
        ValueError, match=r"one entry per task \['patrol', 'interception'\], got \['patrol'\]"
    ):
        preset("{patrol: 300000}")
    with pytest.raises(ValueError, match=r"n_timesteps\[interception\]: must be an integer >= 1, got 0"):
        preset("{patrol: 300000, interception: 0}")
    with pytest.raises(ValueError, match=r"n_timesteps: must be an integer >= 1, got 'many'"):
        preset("many")


def test_preset_errors_name_the_problem(tmp_path):
    bad = tmp_path / "bad.yml"
    bad.write_text("name: x\nalgorithms: [IDDQN]\nseeds: 2\nn_timesteps: 10\neval_episodes: 1\nepisodes: 3\n")
    with pytest.raises(ValueError, match=r"unknown preset keys \['episodes'\]"):
        load_preset(bad)
    bad.write_text("name: x\nalgorithms: [IDDQN, Nope]\nn_timesteps: 10\neval_episodes: 1\n")
    with pytest.raises(ValueError, match="Nope"):
        load_preset(bad)
    bad.write_text("name: x\nalgorithms: [IDDQN]\ntasks: [mowing]\nn_timesteps: 10\neval_episodes: 1\n")
    with pytest.raises(ValueError, match="tasks"):
        load_preset(bad)
    with pytest.raises(ValueError, match="preset must be one of"):
        load_preset("huge")


def test_ablation_rows_change_exactly_one_mechanism_option():
    def options(row):
        kwargs = resolve_run(RunSpec(row, "herding", 0, n_timesteps=10, eval_episodes=1)).entry.model_kwargs
        buffer_kwargs = kwargs["replay_buffer_kwargs"]
        buffer = {k: v for k, v in buffer_kwargs.items() if k.startswith(("use_", "admit_all"))}
        return {**buffer, "adaptive_target_update": kwargs.get("adaptive_target_update", True)}

    full = options("IDDQN")
    assert full == {"use_ts_staging": True, "use_value_admission": True, "use_value_eviction": False,
                    "use_balanced_sampling": True, "use_refresh": True, "admit_all_until_full": True,
                    "adaptive_target_update": True}  # fmt: skip
    changed_by = {
        "IDDQN-no-ts-staging": "use_ts_staging", "IDDQN-no-value-admission": "use_value_admission",
        "IDDQN-value-eviction": "use_value_eviction", "IDDQN-admit-from-start": "admit_all_until_full",
        "IDDQN-no-balanced-sampling": "use_balanced_sampling", "IDDQN-no-refresh": "use_refresh",
        "IDDQN-no-adaptive-target": "adaptive_target_update",
    }  # fmt: skip
    assert list(load_preset("ablations").algorithms) == ["IDDQN", *changed_by]
    for row, option in changed_by.items():
        assert [name for name, value in options(row).items() if value != full[name]] == [option], row


def test_edited_hyperparameter_file_makes_finished_runs_stale(tmp_path, monkeypatch):
    import shutil

    from sb3_ranch.experiments import hparams

    files = tmp_path / "hparams"
    shutil.copytree(hparams.HPARAMS_DIR, files)
    spec = RunSpec(
        "MADQN", "patrol", 0, n_timesteps=150, eval_episodes=1, env_kwargs={"max_cycles": 30},
        hyperparameters={"learning_starts": 30}, hparams_path=str(files / "dqn.yml"),
    )  # fmt: skip
    (first,) = run_grid([resolve_run(spec)], tmp_path / "out", progress=False)
    assert load_finished(tmp_path / "out", resolve_run(spec)) == first
    edited = (files / "dqn.yml").read_text().replace("learning_rate: 0.0005", "learning_rate: 0.0001")
    assert edited != (files / "dqn.yml").read_text()
    (files / "dqn.yml").write_text(edited)
    assert load_finished(tmp_path / "out", resolve_run(spec)) is None  # stale: rerun
    (second,) = run_grid([resolve_run(spec)], tmp_path / "out", progress=False)
    assert second["hyperparameters"]["learning_rate"] == 0.0001 != first["hyperparameters"]["learning_rate"]


def test_grid_checks_every_run_before_starting_one(tmp_path):
    specs = [
        RunSpec("Heuristic", "herding", 0, n_timesteps=1, eval_episodes=1, env_kwargs={"max_cycles": 20}),
        RunSpec("MADQN", "patrol", 0, n_timesteps=90, eval_episodes=1, hyperparameters={"lerning_rate": 1}),
    ]
    with pytest.raises(ValueError, match="lerning_rate"):
        run_grid(resolve_grid(specs), tmp_path, progress=False)
    assert not (tmp_path / "runs").exists()  # the heuristic run before it did not start either
    heuristic = RunSpec("Heuristic", "herding", 0, n_timesteps=1, eval_episodes=1, env_kwargs={"pen_sise": 9})
    with pytest.raises(ValueError, match="pen_sise"):
        resolve_run(heuristic)


@pytest.mark.parametrize("seeds", ['"3"', "2.0", "[-1]", "[]", "0", "true"])
def test_preset_seeds_must_be_a_count_or_a_list(tmp_path, seeds):
    bad = tmp_path / "bad.yml"
    bad.write_text(f"name: x\nalgorithms: [IDDQN]\nseeds: {seeds}\nn_timesteps: 10\neval_episodes: 1\n")
    with pytest.raises(ValueError, match="seeds must be"):
        load_preset(bad)


def test_ablation_rows_run_through_compare_and_report(tmp_path):
    rows = list(load_preset("ablations").algorithms)
    preset_file = _tiny_preset(tmp_path, algorithms=rows, tasks=["herding"], seeds=1, n_timesteps=240)
    assert main(["compare", "--preset", str(preset_file), "--out", str(tmp_path), "--no-progress"]) == 0
    table = _task_rows((tmp_path / "report.md").read_text(), "herding")
    assert table == rows  # IDDQN first, then its 6 ablations
    text = (tmp_path / "report.md").read_text()
    assert all(f"| herding | {row} | SR (%) |" in text for row in rows[1:])  # each tested against IDDQN


def test_ctrl_c_of_a_parallel_compare_stops_every_run_and_starts_none(tmp_path):
    # never finishes: all interrupted; a run's first checkpoint (~90 timesteps) shows it is inside learn()
    preset_file = _tiny_preset(tmp_path, seeds=4, n_timesteps=10**7, checkpoint_freq=90)
    out = tmp_path / "out"
    args = ["compare", "--preset", str(preset_file), "--out", str(out), "--jobs", "2", "--no-progress"]
    proc = _start(args, tmp_path, own_process_group=True)  # as a terminal's foreground job
    started = lambda: sorted(out.glob("tensorboard/*"))  # noqa: E731
    learning = lambda: len({p.parents[2] for p in out.glob("runs/*/*/*/checkpoints/step_*/manifest.json")})  # noqa: E731
    _wait_for(lambda: learning() == 2 or proc.poll() is not None)
    os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C does: every process of the group gets SIGINT
    _, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 130, stderr
    assert [p.name for p in started()] == ["patrol_MADQN_seed0_1", "patrol_MADQN_seed1_1"]  # none after
    for seed in (0, 1):
        checkpoints = out / "runs" / "patrol" / "MADQN" / f"seed_{seed}" / "checkpoints"
        newest = max(checkpoints.glob("step_*"), key=lambda path: int(path.name.split("_")[1]))
        assert DQN.load(newest / "model.zip").num_timesteps > 90  # saved on Ctrl-C, after the first
    assert not list(out.glob("runs/*/*/*/result.json"))
