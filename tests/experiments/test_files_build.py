"""Every learner row builds from its shipped hyperparameter file on every task and acts: a file entry that
its row's env or policy cannot take (e.g. ``common_reward`` for a row that trains on the joint env) fails
here, not hours into a grid."""

from __future__ import annotations

import pytest

from sb3_ranch.experiments.algorithms import ALGORITHMS
from sb3_ranch.experiments.presets import load_preset
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model
from sb3_ranch.tasks import TASKS

LEARNERS = [row for row in load_preset("standard").algorithms if not ALGORITHMS[row].is_heuristic]


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("row", LEARNERS)
def test_the_shipped_file_builds_and_acts(row: str, task: str) -> None:
    model = build_model(resolve_run(RunSpec(row, task, seed=0, n_timesteps=10, eval_episodes=1)))
    env = model.get_env()
    actions, _ = model.predict(env.reset(), deterministic=True)
    env.step(actions)
    env.close()
