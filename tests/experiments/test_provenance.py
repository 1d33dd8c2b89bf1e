"""Result records name the code that made them (``versions.commit``), and the report shows it."""

import subprocess
from pathlib import Path

import sb3_ranch
from sb3_ranch.experiments.training import source_commit

PACKAGE = Path(sb3_ranch.__file__).resolve().parent


def test_source_commit_is_the_checkouts_head():
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=PACKAGE, capture_output=True, text=True, check=True
    ).stdout.strip()
    commit = source_commit()
    assert commit is not None and commit.removesuffix("+dirty") == head


def test_source_commit_marks_uncommitted_edits(tmp_path):
    repo = tmp_path / "repo"
    package = repo / "sb3_ranch"
    package.mkdir(parents=True)
    (repo / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    (package / "a.py").write_text("x = 1\n")
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], cwd=repo, check=True)
    subprocess.run([*git, "add", "."], cwd=repo, check=True)
    subprocess.run([*git, "commit", "-qm", "c"], cwd=repo, check=True)
    clean = source_commit(package)
    assert clean is not None and len(clean) == 40 and not clean.endswith("+dirty")
    (package / "a.py").write_text("x = 2\n")
    assert source_commit(package) == clean + "+dirty"


def test_source_commit_is_none_outside_a_checkout(tmp_path):
    package = tmp_path / "site-packages" / "sb3_ranch"
    package.mkdir(parents=True)
    assert source_commit(package) is None
