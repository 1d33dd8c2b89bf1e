"""The wheel ships every module and the hyperparameter files: a non-editable install finds its presets.

Builds the wheel of this checkout with pip (no network, no build isolation: setuptools is installed),
unpacks it into a temporary folder and imports the package from there in a fresh interpreter.
"""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", out]
    subprocess.run([*command, ROOT], check=True, capture_output=True)
    (path,) = out.glob("sb3_ranch-*.whl")
    return path


def test_wheel_holds_every_module_and_hyperparameter_file(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "sb3_ranch").rglob("*.py")}
    assert modules - names == set()  # a new subpackage must be listed in pyproject.toml
    hparams = {"sb3_ranch/" + p.relative_to(ROOT).as_posix() for p in (ROOT / "zoo_hparams").rglob("*.yml")}
    assert hparams and hparams - names == set()


def test_installed_wheel_loads_presets_and_hyperparameters(wheel, tmp_path):
    zipfile.ZipFile(wheel).extractall(tmp_path / "site")
    script = (
        "from sb3_ranch.experiments.hparams import HPARAMS_DIR, load_hparams\n"
        "from sb3_ranch.experiments.presets import load_preset\n"
        "print(HPARAMS_DIR)\n"
        "print(load_preset('smoke').name, load_hparams('iddqn', 'RanchHerding-v0')['gamma'])\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "SB3_RANCH_HPARAMS_DIR"}
    env["PYTHONPATH"] = str(tmp_path / "site")  # before site-packages (and the editable install's finder)
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, check=True
    )
    directory, loaded = done.stdout.splitlines()
    assert Path(directory) == tmp_path / "site" / "sb3_ranch" / "zoo_hparams"
    from sb3_ranch.experiments.hparams import HPARAMS_DIR, read_file

    shipped = read_file(HPARAMS_DIR / "iddqn.yml")["RanchHerding-v0"]["gamma"]
    assert loaded == f"smoke {shipped}"
