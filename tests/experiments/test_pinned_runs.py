"""Seeded runs give the results pinned in ``pinned_runs.json``: a refactor of the experiment tooling that
changes no behaviour leaves every number of ``result.json`` as it was.

The pinned runs: one smoke-preset run of every row (each task, both seeds among them) and one IDDQN run
on the tuned hyperparameters of ``pinned_iddqn.yml`` (a copy of ``zoo_hparams/iddqn.yml`` at the time
of pinning, so that retuning the shipped file does not move the pin) with a small ``n_timesteps``.
Everything of the result record is compared except the wall-clock ``timing`` and the ``versions``.

A deliberate behaviour change (new defaults of an env, an algorithm or a buffer) moves the pin: rerun
``python tests/experiments/test_pinned_runs.py`` (it rewrites this platform's record in ``pinned_runs.json``)
and say why in the commit message. Like the env fingerprints (``tests/envs/test_fingerprint.py``), the
file keeps one record per platform the bits depend on: ``numerics_platform()`` (numpy, pymunk and numba
versions, numpy's SIMD level: the herding reward's ``cos`` / ``tanh`` / ``log1p`` / ``exp`` differ in their
last bits between AVX2 and AVX-512 machines) plus the torch and SB3 versions that train the networks; on a
platform without a record the pin is skipped, naming the platform and the command that records it.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest
import stable_baselines3
import torch

from sb3_ranch.envs.fingerprint import numerics_platform
from sb3_ranch.experiments.presets import grid_specs, load_preset
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import execute_run

HERE = Path(__file__).resolve().parent
PINNED = HERE / "pinned_runs.json"
#: (row, task, seed) of the smoke grid's runs that are pinned: every row once, every task two or three times
SMOKE_RUNS = (
    ("IDDQN", "patrol", 0),
    ("MADDQN", "interception", 1),
    ("ISTD3", "herding", 0),
    ("MATD3", "interception", 1),
    ("MADQN", "patrol", 1),
    ("PER-DDQN", "herding", 1),
    ("Heuristic", "interception", 0),
)


def pinned_specs() -> dict[str, RunSpec]:
    """The pinned runs by name."""
    smoke = {(spec.algorithm, spec.task, spec.seed): spec for spec in grid_specs(load_preset("smoke"))}
    specs = {f"smoke/{task}/{row}/seed_{seed}": smoke[row, task, seed] for row, task, seed in SMOKE_RUNS}
    # learning_starts is 5000 there: 6000 timesteps (500 steps of 4 games x 3 robots) train for 1000
    specs["tuned/herding/IDDQN/seed_0"] = RunSpec(
        algorithm="IDDQN",
        task="herding",
        seed=0,
        n_timesteps=6000,
        eval_episodes=2,
        eval_freq=3000,
        curve_episodes=1,
        env_kwargs={"max_cycles": 60},
        hparams_path=str(HERE / "pinned_iddqn.yml"),
    )
    return specs


def comparable(result: dict[str, Any]) -> dict[str, Any]:
    """The result record without what legitimately differs between runs (wall clock, versions, how the
    training was carried out (checkpoints, resume point), and the absolute path of the hyperparameter
    file, which depends on the checkout's location)."""
    kept = {key: value for key, value in result.items() if key not in ("timing", "versions", "training")}
    kept["spec"] = {**kept["spec"], "hparams_path": None}
    return json.loads(json.dumps(kept, allow_nan=True))


def _same(actual: Any, expected: Any, where: str) -> None:
    """Recursive equality; floats to 1e-12 relative (NaN equals NaN), naming the first difference."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and actual.keys() == expected.keys(), where
        for key in expected:
            _same(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for index, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _same(a, e, f"{where}[{index}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert isinstance(actual, int | float), where
        both_nan = math.isnan(actual) and math.isnan(expected)
        assert both_nan or math.isclose(actual, expected, rel_tol=1e-12), f"{where}: {actual!r}, {expected!r}"
    else:
        assert actual == expected, f"{where}: {actual!r} != pinned {expected!r}"


def training_platform() -> dict[str, str]:
    """What a seeded training run's bits depend on besides this package: the env fingerprints' platform
    (``numerics_platform``) and the torch and SB3 versions."""
    return {
        **numerics_platform(),
        "torch": torch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
    }


def pinned_records() -> list[dict[str, Any]]:
    """``[{"platform": training_platform(), "runs": {name: result}}, ...]``, one per platform pinned on."""
    return json.loads(PINNED.read_text(encoding="utf-8"))["records"]


def _this_platform() -> dict[str, Any] | None:
    return next((r["runs"] for r in pinned_records() if r["platform"] == training_platform()), None)


@pytest.mark.skipif(
    _this_platform() is None,
    reason=f"no pin for {training_platform()} (pinned: {[r['platform'] for r in pinned_records()]}); "
    "`python tests/experiments/test_pinned_runs.py` records one",
)
@pytest.mark.parametrize("name", list(pinned_specs()))
def test_seeded_run_gives_the_pinned_result(name, tmp_path):
    result = execute_run(resolve_run(pinned_specs()[name]), tmp_path)
    _same(comparable(result), _this_platform()[name], name)


@pytest.mark.parametrize("record", pinned_records(), ids=lambda record: record["platform"]["simd"])
def test_pinned_runs_train_and_differ(record):
    """The pin is not vacuous: the learners trained (a learning curve of several points) and the runs'
    numbers differ from each other."""
    pinned = record["runs"]
    assert set(pinned) == set(pinned_specs())
    returns = {name: result["summary"]["team_return"] for name, result in pinned.items()}
    assert len(set(returns.values())) == len(returns)
    assert all(len(r["curve"]) >= 2 for name, r in pinned.items() if "Heuristic" not in name)


def _write_pin() -> None:
    from sb3_ranch.experiments.training import use_one_torch_thread

    use_one_torch_thread()
    with tempfile.TemporaryDirectory() as out:
        specs = pinned_specs().items()
        results = {name: comparable(execute_run(resolve_run(spec), Path(out))) for name, spec in specs}
    here = training_platform()
    records = [r for r in pinned_records() if r["platform"] != here]
    text = json.dumps({"records": [*records, {"platform": here, "runs": results}]}, indent=1, allow_nan=True)
    PINNED.write_text(text + "\n", encoding="utf-8")
    print(f"wrote {PINNED} ({len(results)} runs for {here}; {len(records)} other record(s) kept)")


if __name__ == "__main__":
    sys.exit(_write_pin())
