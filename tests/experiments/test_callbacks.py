"""Callbacks on real training runs: TensorBoard tags, learning curve, checkpoints, save on interrupt."""

import os
import signal

import numpy as np
import pytest
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_ranch.envs import make_parallel_env, make_vec_env
from sb3_ranch.experiments.callbacks import (
    LearningCurveCallback,
    TaskMetricsCallback,
    checkpoint_callback,
    learn_saving_on_interrupt,
    replay_buffer_path,
)

ENV_KWARGS = {"max_cycles": 25}  # 8 episodes in 600 timesteps of 3 robots: SB3 dumps its logs twice


def _model(tmp_path, **kwargs):
    env = make_vec_env("patrol", n_envs=1, seed=0, **ENV_KWARGS)
    return DQN("MlpPolicy", env, learning_starts=100, seed=0, tensorboard_log=str(tmp_path / "tb"), **kwargs)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("callbacks")
    model = _model(tmp_path)
    curve = LearningCurveCallback(
        make_parallel_env("patrol", **ENV_KWARGS), eval_freq=240, n_episodes=1, seed=7
    )
    checkpoints = checkpoint_callback(300, model.n_envs, tmp_path / "checkpoints", "model")
    model.learn(600, callback=CallbackList([TaskMetricsCallback(), curve, checkpoints]), tb_log_name="run")
    events = EventAccumulator(str(next((tmp_path / "tb").glob("run_*"))))
    events.Reload()
    return tmp_path, curve, events


def test_tensorboard_has_sb3_scalars_success_rate_and_task_metrics(trained):
    _, _, events = trained
    tags = set(events.Tags()["scalars"])
    expected = {
        "rollout/ep_rew_mean",
        "rollout/success_rate",
        "rollout/team_return",
        "train/loss",
        "task/completion_time",
        "task/team_path_length",
        "task/collisions",
        "task/coverage",
        "task/predators_detected",
        "eval/success_rate",
        "eval/team_return",
    }
    assert expected <= tags, expected - tags
    # 25 steps of 0.2 s per episode: every episode of the first 600 timesteps hits the time limit at 5 s.
    completion_times = [e.value for e in events.Scalars("task/completion_time")]
    assert len(completion_times) >= 2 and completion_times == pytest.approx([5.0] * len(completion_times))
    assert all(0.0 <= e.value <= 1.0 for e in events.Scalars("rollout/success_rate"))


def test_learning_curve_points(trained):
    _, curve, events = trained
    steps = [point["timesteps"] for point in curve.curve]
    assert steps == [
        0.0,
        240.0,
        480.0,
        600.0,
    ]  # before training, every 240 timesteps (80 steps x 3), at the end
    assert all(
        np.isfinite(point["team_return"]) and 0.0 <= point["success_rate"] <= 1.0 for point in curve.curve
    )
    assert [e.step for e in events.Scalars("eval/team_return")] == [int(s) for s in steps]


def test_checkpoints_every_n_timesteps(trained):
    tmp_path, _, _ = trained
    saved = sorted(p.name for p in (tmp_path / "checkpoints").glob("*.zip"))
    assert saved == ["model_300_steps.zip", "model_600_steps.zip"]
    DQN.load(tmp_path / "checkpoints" / "model_600_steps.zip")


class _InterruptAt(BaseCallback):
    def __init__(self, timesteps: int):
        super().__init__()
        self.timesteps = timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.timesteps:
            raise KeyboardInterrupt
        return True


def test_interrupt_saves_a_loadable_model(tmp_path):
    model = _model(tmp_path)
    path = tmp_path / "interrupted.zip"
    with pytest.raises(KeyboardInterrupt):
        learn_saving_on_interrupt(model, path, total_timesteps=10_000, callback=_InterruptAt(210))
    loaded = DQN.load(path)
    assert loaded.num_timesteps == model.num_timesteps == 210
    obs = make_vec_env("patrol", seed=1, **ENV_KWARGS).reset()
    assert np.array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )


class _CtrlCInFinalizer:
    """Sends this process a real SIGINT from ``__del__``, where Python ignores exceptions (the case that
    made CI's Ctrl-C test hang: the interrupt landed in the import machinery's weakref callback)."""

    def __del__(self) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        sum(range(1000))  # the handler runs here, inside the finalizer


class _SignalAt(BaseCallback):
    """Ctrl-C once ``timesteps`` is reached, delivered where a ``KeyboardInterrupt`` would be lost."""

    def __init__(self, timesteps: int):
        super().__init__()
        self.timesteps, self.sent = timesteps, False

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.timesteps and not self.sent:
            self.sent = True
            _CtrlCInFinalizer()  # dropped at once: __del__ runs now
        return True


def test_ctrl_c_stops_learn_at_the_next_step_and_saves(tmp_path):
    model = _model(tmp_path)
    path = tmp_path / "interrupted.zip"
    handler = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        learn_saving_on_interrupt(model, path, total_timesteps=10_000, callback=_SignalAt(210))
    assert signal.getsignal(signal.SIGINT) is handler  # the caller's handler is back
    assert DQN.load(path).num_timesteps == model.num_timesteps == 210  # stopped in the step it came
    assert replay_buffer_path(path).is_file()


def test_frequencies_are_validated():
    with pytest.raises(ValueError, match="eval_freq"):
        LearningCurveCallback(make_parallel_env("patrol"), eval_freq=0, n_episodes=1, seed=0)
    with pytest.raises(ValueError, match="checkpoint_freq"):
        checkpoint_callback(0, 3, "x", "model")
