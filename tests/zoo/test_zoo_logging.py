"""What a real rl_zoo3 train of ours leaves behind for a person: TensorBoard event files with the
harness's tags (read back with tensorboard's EventAccumulator) and the Monitor CSV that rl_zoo3's plot
scripts read (loaded with SB3's ``load_results``, the function ``rl_zoo3.plots.plot_train`` calls)."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.monitor import load_results
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_ranch.experiments.hparams import algorithm_class
from sb3_ranch.zoo.cli import main

ENV_ID = "RanchInterception-v0"
N_TIMESTEPS = 1500  # 500 vec-env steps of one game of 3 robots: 12 finished 40-step games at most


def _scalars(tb_dir) -> dict[str, list[float]]:
    (event_file,) = tb_dir.rglob("events.out.tfevents.*")
    accumulator = EventAccumulator(str(event_file))
    accumulator.Reload()
    return {tag: [e.value for e in accumulator.Scalars(tag)] for tag in accumulator.Tags()["scalars"]}


@pytest.fixture(scope="module")
def dqn_run(tmp_path_factory):
    """``zoo train --algo dqn -tb DIR`` with dqn.yml (SB3's DQN) on interception, 40-step episodes."""
    folder = tmp_path_factory.mktemp("zoo_logging")
    argv = ["train", "--algo", "dqn", "--env", ENV_ID, "-f", str(folder), "-tb", str(folder / "tb")]
    argv += ["-n", str(N_TIMESTEPS), "--eval-freq", "-1", "--seed", "0", "--verbose", "0"]
    argv += ["-params", "n_envs:1", "learning_starts:100"]  # the file's values outlast this short run
    assert main([*argv, "--env-kwargs", "max_cycles:40", "--log-interval", "3"]) == 0
    return folder


@pytest.mark.slow
def test_tensorboard_has_the_harness_tags_next_to_sb3s(dqn_run):
    scalars = _scalars(dqn_run / "tb")
    assert {"rollout/ep_rew_mean", "train/loss", "rollout/success_rate", "rollout/team_return"} <= set(
        scalars
    )
    task_tags = {tag for tag in scalars if tag.startswith("task/")}
    assert {"task/path_length", "task/team_path_length", "task/collisions"} <= task_tags
    assert "task/animals_escaped" in task_tags  # a metric of the interception task itself
    assert all(0.0 <= value <= 1.0 for value in scalars["rollout/success_rate"])
    assert all(value > 0.0 for value in scalars["task/path_length"])
    # the logged team returns are means of the games' team returns in the Monitor CSV
    team_returns = load_results(str(dqn_run / "dqn" / f"{ENV_ID}_1"))["team_return"]
    for value in scalars["rollout/team_return"]:
        assert team_returns.min() - 1e-6 <= value <= team_returns.max() + 1e-6


@pytest.mark.slow
def test_monitor_csv_has_one_row_per_robot_episode_for_the_zoo_plots(dqn_run):
    run = dqn_run / "dqn" / f"{ENV_ID}_1"
    assert [p.name for p in run.glob("*.monitor.csv")] == ["0.monitor.csv"]
    rows = load_results(str(run))
    model = algorithm_class("dqn").load(run / f"{ENV_ID}.zip")
    assert {"r", "l", "t", "team_return", "is_success"} <= set(rows.columns)
    # each finished game gives one row per robot (3), each row's `l` counts vec-env steps, so the
    # rows' lengths add up to the SB3 timesteps of the finished games
    assert len(rows) > 0 and len(rows) % 3 == 0
    games = rows["team_return"].to_numpy(dtype=float).reshape(-1, 3)
    assert np.allclose(games, games[:, :1])  # the three robots of a game share its team return
    assert model.num_timesteps - 3 * 40 < rows["l"].sum() <= model.num_timesteps
    assert (rows["l"] <= 40).all()


@pytest.mark.slow
@pytest.mark.parametrize("y_axis", ["reward", "success"])
def test_rl_zoo3_plot_train_draws_the_run(dqn_run, monkeypatch, y_axis):
    from matplotlib import pyplot as plt
    from rl_zoo3.plots import plot_train

    argv = ["plot_train", "-a", "dqn", "-e", ENV_ID, "-f", str(dqn_run), "-w", "3", "-y", y_axis]
    monkeypatch.setattr("sys.argv", argv)
    try:
        plot_train()
        (line,) = plt.gcf().axes[0].lines  # one curve: our run (nothing drawn without a monitor file)
        timesteps = load_results(str(dqn_run / "dqn" / f"{ENV_ID}_1"))["l"].sum()
        assert line.get_xdata().max() == timesteps  # x axis: SB3 timesteps, i.e. robot transitions
    finally:
        plt.close("all")
