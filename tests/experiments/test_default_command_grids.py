"""The default command's figures (docs/experiments.md, "Five seeds of the default command") are the runs of
the study grids that ran each task's files' level: those grids' runs resolve to exactly what
``sb3-ranch train --algo ROW --task T --seed S`` (no other flag) trains. A file change that moves a task's
settings away from its grid fails here, so the docs cannot go on quoting a grid the files no longer run."""

from __future__ import annotations

from pathlib import Path

import pytest

from sb3_ranch.experiments.hparams import load_entry
from sb3_ranch.experiments.presets import grid_specs, load_preset
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.tasks import env_id_of

STUDIES = Path(__file__).resolve().parents[2] / "studies"
#: the grid whose runs stand for the default command on each task
DEFAULT_GRIDS = {
    "patrol": "ladder_none_difference.yml",
    "interception": "interception_common_reward_600k.yml",
    "herding": "ladder_none_polar.yml",
}
#: env kwargs a grid may spell out at their env default (the hint aliases, off at the entity levels)
EXPLICIT_DEFAULTS = {"obs_role_target": False, "obs_role_direction": False}


def _env_kwargs(kwargs: dict) -> dict:
    return {key: value for key, value in kwargs.items() if EXPLICIT_DEFAULTS.get(key, object()) != value}


@pytest.mark.parametrize("task", sorted(DEFAULT_GRIDS))
@pytest.mark.parametrize("row", ["MADDQN", "IDDQN"])
def test_the_grid_runs_what_the_default_command_trains(task: str, row: str) -> None:
    grid = [spec for spec in grid_specs(load_preset(STUDIES / DEFAULT_GRIDS[task])) if spec.task == task]
    spec = next(spec for spec in grid if spec.algorithm == row)
    ran = resolve_run(spec)
    budget = load_entry(ran.entry.algo, env_id_of(task)).n_timesteps
    assert spec.n_timesteps == budget  # the files' budget
    default = resolve_run(RunSpec(row, task, spec.seed, n_timesteps=budget, eval_episodes=spec.eval_episodes))
    assert ran.model_class is default.model_class
    assert ran.entry.model_kwargs == default.entry.model_kwargs
    assert ran.entry.n_envs == default.entry.n_envs
    assert _env_kwargs(ran.env_kwargs) == _env_kwargs(default.env_kwargs)
