"""``python -m sb3_ranch.zoo`` in a real subprocess: bad options end in one line on stderr with exit
status 2 (no rl_zoo3 usage text, no traceback), and ``enjoy --help`` shows the options enjoy accepts."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sb3_ranch.zoo.cli import main


def _zoo(*argv: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "sb3_ranch.zoo", *argv]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["train", "--algo", "nope", "--env", "RanchHerding-v0"],
         "sb3-ranch zoo train: error: argument --algo: invalid choice: 'nope'"),
        (["enjoy", "--algo", "iddqn", "--env", "RanchHerding-v0", "-f", "/missing"],
         "sb3-ranch zoo enjoy: error: no trained iddqn model for RanchHerding-v0 in '/missing'"),
        (["optimize", "--algo", "iddqn", "--env", "RanchHerding-v0", "--storage", "bogus://x"],
         "sb3-ranch zoo optimize: error: --storage 'bogus://x' is not a usable database URL"),
    ],
)  # fmt: skip
def test_bad_options_give_one_line_on_stderr_and_status_2(argv, expected):
    result = _zoo(*argv)
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(expected), lines[0]
    assert "Traceback" not in result.stdout and "usage:" not in result.stdout


def test_bad_storage_with_a_study_name_fails_at_once_in_one_line(tmp_path, capsys):
    argv = ["optimize", "--algo", "ddqn", "--env", "RanchPatrol-v0", "--study-name", "s"]
    assert main([*argv, "--storage", "postgresql+nodriver://u@127.0.0.1/db"]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert "is not a usable database URL" in line and "nodriver" in line


def test_enjoy_help_without_env_shows_our_enjoy_options(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["enjoy", "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: sb3-ranch zoo enjoy")
    for option in ("--env", "--algo", "--deterministic", "--num-threads", "--stochastic", "--load-best"):
        assert option in out
