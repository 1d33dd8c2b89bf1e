"""The sb3-ranch CLI: complete --help, one-line errors (exit 2), evaluate, train, report, record, zoo."""

import json
import subprocess
import sys

import imageio.v2 as imageio
import numpy as np
import pytest

from sb3_ranch.experiments.cli import build_parser, main

SUBCOMMANDS = ("train", "evaluate", "compare", "report", "record")


def _subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return action.choices


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_help_is_complete(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    subparser = _subparsers()[command]
    assert subparser.description and subparser.description.split()[0] in text
    for action in subparser._actions:
        assert action.help, f"{command}: {action.dest} has no help"
        for option in action.option_strings:
            assert option in text


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert all(command in text for command in (*SUBCOMMANDS, "zoo"))


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["train", "--algo", "FOO", "--task", "patrol"], "invalid choice: 'FOO'"),
        (["train", "--algo", "IDDQN"], "--task"),
        (["compare", "--preset", "smoke", "--out", "x", "--jobs", "0"], "integer >= 1"),
        (["compare", "--preset", "huge", "--out", "x"], "preset must be one of"),
        (
            ["compare", "--preset", "smoke", "--out", "x", "--address", "ray://h:1"],
            "--address needs --backend ray",
        ),
        (["evaluate", "--task", "patrol"], "one of the arguments --model --heuristic is required"),
        (
            ["evaluate", "--task", "patrol", "--model", "missing.zip", "--algo", "MADQN"],
            "model file not found",
        ),
        (["evaluate", "--task", "patrol", "--model", "missing.zip"], "--algo is required"),
        (["record", "--task", "patrol", "--heuristic", "--out", "video.txt"], "must end in .gif or .mp4"),
        (["report", "no/such/folder"], "no such folder"),
        (["report", "--out", "no/such/folder"], "no such folder"),
        (["report"], "one of the arguments dir --out is required"),
        (["report", "a", "--out", "b"], "argument --out: not allowed with argument dir"),
        (["evaluate", "--heuristic", "--task", "herding", "--env-kwarg", "foo=1"], "env_kwargs: foo"),
        (
            ["record", "--heuristic", "--task", "patrol", "--out", "a.gif", "--env-kwarg", "n_cattle=x"],
            "n_cattle",
        ),
        (["train", "--algo", "MADQN", "--task", "patrol", "--env-kwarg", "bogus"], "KEY=VALUE"),
        (["train", "--algo", "MADQN", "--task", "patrol", "--device", "nonsense"], "not a torch device"),
        (
            [
                "train",
                "--algo",
                "MADQN",
                "--task",
                "patrol",
                "--env-kwarg",
                "n_robots=0",
                "--timesteps",
                "10",
            ],
            "n_robots",
        ),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exit_info:
        code = exit_info.code
    captured = capsys.readouterr()
    err = captured.err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and fragment in err, err
    assert err.startswith("sb3-ranch")
    assert captured.out == ""  # validated before anything (a path, a plan) is printed


@pytest.mark.parametrize("command", ["train", "compare"])
def test_an_output_folder_that_is_a_file_fails_before_anything_is_printed(command, tmp_path, capsys):
    taken = tmp_path / "taken"
    taken.write_text("not a folder")
    run = ["--algo", "MADQN", "--task", "patrol", "--timesteps", "10"] if command == "train" else []
    preset = ["--preset", "smoke"] if command == "compare" else []
    assert main([command, *run, *preset, "--out", str(taken)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and f"--out: {taken} exists and is not a folder" in captured.err


def test_console_script_error_has_no_traceback(tmp_path):
    bad = tmp_path / "bad.yml"
    bad.write_text("name: x\nalgorithms: [IDDQN]\nn_timesteps: 10\neval_episodes: 1\nepisodes: 3\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sb3_ranch.experiments.cli",
            "compare",
            "--preset",
            str(bad),
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"sb3-ranch compare: error: {bad}: unknown preset keys ['episodes']; allowed: "
        "['algorithms', 'checkpoint_freq', 'curve_episodes', 'description', 'env_kwargs', 'eval_episodes', "
        "'eval_freq', 'hyperparameters', 'n_timesteps', 'name', 'paper_settings', 'seeds', 'tasks']"
    )


def test_evaluate_heuristic_prints_metrics(tmp_path, capsys):
    out = tmp_path / "metrics.json"
    assert main(["evaluate", "--heuristic", "--task", "herding", "--episodes", "2", "--json", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(out.read_text())
    assert printed["algorithm"] == "Heuristic" and printed["n_episodes"] == 2
    assert {"success_rate", "team_return", "completion_time", "path_length", "collisions"} <= set(printed)
    assert 0.0 <= printed["success_rate"] <= 1.0


def test_train_then_evaluate_and_report(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default --out: the current folder
    argv = [
        "train",
        "--algo",
        "MADQN",
        "--task",
        "patrol",
        "--timesteps",
        "300",
        "--eval-episodes",
        "2",
        "--env-kwarg",
        "max_cycles=40",
        "--no-progress-bar",
        "--tensorboard-log",
        str(tmp_path / "tb"),
    ]
    assert main(argv) == 0
    _, paths, printed = capsys.readouterr().out.split("\n", 2)
    trained = json.loads(printed)
    assert paths.startswith("model and checkpoints: runs/patrol/MADQN/seed_0;")  # no runs/runs/
    model = tmp_path / "runs" / "patrol" / "MADQN" / "seed_0" / "model.zip"
    assert model.is_file() and trained["n_episodes"] == 2
    assert list((tmp_path / "tb" / "patrol_MADQN_seed0_1").glob("events.out.tfevents.*"))
    # evaluate reads the env kwargs (max_cycles=40) and the first evaluation seed from the result.json
    # beside the model, so without --seed it repeats the run's own evaluation episodes.
    evaluate = ["evaluate", "--model", str(model), "--task", "patrol", "--episodes", "2"]
    assert main([*evaluate, "--algo", "MADQN"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    assert evaluated["episode_length"] <= 40
    assert evaluated["team_return"] == pytest.approx(trained["team_return"])  # same greedy episodes
    # the shaped-reward episodes are rescored with the paper's reward, as the run's own evaluation did
    assert np.isfinite(trained["paper_return"])
    assert evaluated["paper_return"] == pytest.approx(trained["paper_return"])
    assert main([*evaluate, "--algo", "MADQN", "--seed", "0"]) == 0
    assert json.loads(capsys.readouterr().out)["team_return"] != pytest.approx(trained["team_return"])
    assert main([*evaluate, "--algo", "IDDQN"]) == 2
    assert "was trained as MADQN" in capsys.readouterr().err
    assert main(["evaluate", "--model", str(model), "--task", "herding", "--algo", "MADQN"]) == 2
    assert "was trained on patrol" in capsys.readouterr().err
    assert main(["report", "."]) == 0
    assert "| MADQN |" in (tmp_path / "report.md").read_text()
    (tmp_path / "report.md").unlink()
    assert main(["report", "--out", "."]) == 0  # compare's and train's name for the folder works too
    assert "| MADQN |" in (tmp_path / "report.md").read_text()


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_record_heuristic_video_and_trajectory(tmp_path, capsys, suffix):
    video = tmp_path / f"herding{suffix}"
    argv = ["record", "--heuristic", "--task", "herding", "--out", str(video), "--env-kwarg", "max_cycles=20"]
    assert main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    frames = imageio.mimread(video)  # the MP4 through imageio-ffmpeg (a declared dependency)
    assert len(frames) == printed["frames"] == 21  # the reset frame and one per step
    assert frames[0].ndim == 3 and frames[0].shape[2] in (3, 4) and frames[0].std() > 10
    assert (tmp_path / "herding.png").stat().st_size > 10_000


def test_train_takes_the_whole_run_from_a_preset():
    from sb3_ranch.experiments.commands import _train_spec
    from sb3_ranch.experiments.presets import load_preset

    paper = load_preset("paper")
    argv = ["train", "--algo", "IDDQN", "--task", "herding", "--preset", "paper"]
    spec = _train_spec(build_parser().parse_args(argv))
    assert spec.checkpoint_freq == paper.checkpoint_freq > 0  # a 1.5e7-step run keeps checkpoints
    assert (spec.n_timesteps, spec.eval_freq) == (paper.n_timesteps, paper.eval_freq)
    assert spec.env_kwargs == dict(paper.env_kwargs)
    flags = ["--checkpoint-freq", "0", "--timesteps", "99"]
    spec = _train_spec(build_parser().parse_args([*argv, *flags]))
    assert (spec.checkpoint_freq, spec.n_timesteps) == (0, 99)  # flags win
