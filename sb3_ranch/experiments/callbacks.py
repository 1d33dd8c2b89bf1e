"""Training callbacks: task metrics in TensorBoard, learning curves, checkpoints, Ctrl-C safe saving.

- :class:`TaskMetricsCallback` records, at every episode end, the env's end-of-episode infos as
  ``task/<key>`` means (``completion_time``, ``team_path_length``, ``collisions``, ``coverage``, ...) and
  ``rollout/team_return``; SB3 itself logs ``rollout/ep_rew_mean`` and, from the infos' ``is_success``,
  ``rollout/success_rate``. They are written whenever SB3 dumps its logs (every ``log_interval`` episodes).
- :class:`LearningCurveCallback` runs greedy evaluation episodes every ``eval_freq`` timesteps (and once
  before training) and keeps the points of the learning curve; each point is logged as ``eval/...``.
- :func:`checkpoint_callback` wraps SB3's ``CheckpointCallback`` with a frequency in *timesteps* (SB3
  counts calls, i.e. vector steps of ``num_envs`` timesteps each).
- :func:`learn_saving_on_interrupt` runs ``model.learn`` and, on Ctrl-C, saves the model (and its replay
  buffer) before re-raising.
"""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

from sb3_ranch.experiments.evaluation import evaluate, model_policy, summarize

#: end-of-episode infos that are bookkeeping of SB3 / SuperSuit, not task metrics.
_NOT_METRICS = frozenset(
    {"is_success", "TimeLimit.truncated", "terminal_observation", "episode", "team_return"}
)


class TaskMetricsCallback(BaseCallback):
    """Log the task metrics of every finished episode (mean over robots and episodes) as ``task/<key>``."""

    def _on_step(self) -> bool:
        dones = self.locals.get("dones")
        infos = self.locals.get("infos")
        if dones is None or infos is None:
            return True
        for index in np.flatnonzero(dones):
            info = infos[index]
            for key, value in info.items():
                if key not in _NOT_METRICS and isinstance(value, int | float | bool | np.number | np.bool_):
                    self.logger.record_mean(f"task/{key}", float(value))
            episode = info.get("episode")
            if isinstance(episode, dict) and "team_return" in episode:
                self.logger.record_mean("rollout/team_return", float(episode["team_return"]))
        return True


class LearningCurveCallback(BaseCallback):
    """Greedy evaluation every ``eval_freq`` timesteps; the points are kept in :attr:`curve`.

    :param eval_env: a ``ParallelEnv`` of the training task (same action mode as the training env).
    :param eval_freq: timesteps between evaluations (> 0).
    :param n_episodes: episodes per evaluation.
    :param seed: seed of the first evaluation episode (the same episodes at every evaluation).
    """

    def __init__(self, eval_env: ParallelEnv, eval_freq: int, n_episodes: int, seed: int, verbose: int = 0):
        super().__init__(verbose)
        if eval_freq < 1:
            raise ValueError(f"eval_freq must be >= 1, got {eval_freq}")
        self.eval_env, self.eval_freq, self.n_episodes, self.seed = eval_env, eval_freq, n_episodes, seed
        self.curve: list[dict[str, float]] = []
        self._next_eval = 0

    def _evaluate(self) -> None:
        summary = summarize(evaluate(self.eval_env, model_policy(self.model), self.n_episodes, self.seed))
        self.curve.append({"timesteps": float(self.num_timesteps), **summary})
        for key in ("team_return", "success_rate", "path_length", "completion_time", "collisions"):
            self.logger.record(f"eval/{key}", summary[key])
        if "task/heading_change_per_m" in summary:
            self.logger.record("eval/heading_change_per_m", summary["task/heading_change_per_m"])
        self.logger.dump(self.num_timesteps)
        self._next_eval = self.num_timesteps + self.eval_freq

    def _on_training_start(self) -> None:
        if not self.curve:
            self._evaluate()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next_eval:
            self._evaluate()
        return True

    def _on_training_end(self) -> None:
        if self.curve[-1]["timesteps"] < self.num_timesteps:
            self._evaluate()


def checkpoint_callback(
    checkpoint_freq: int, num_envs: int, save_path: Path, name_prefix: str
) -> BaseCallback:
    """SB3's ``CheckpointCallback`` saving every ``checkpoint_freq`` *timesteps* (rounded to vector steps)."""
    if checkpoint_freq < 1:
        raise ValueError(f"checkpoint_freq must be >= 1, got {checkpoint_freq}")
    return CheckpointCallback(max(1, checkpoint_freq // num_envs), str(save_path), name_prefix=name_prefix)


class _StopRequest(BaseCallback):
    """Ends ``learn`` at the next step once :attr:`requested` is set (by the SIGINT handler)."""

    def __init__(self) -> None:
        super().__init__()
        self.requested = False

    def _on_step(self) -> bool:
        return not self.requested


def learn_saving_on_interrupt(
    model: BaseAlgorithm, interrupt_path: Path, **learn_kwargs: Any
) -> BaseAlgorithm:
    """``model.learn(**learn_kwargs)``; on Ctrl-C save the model to ``interrupt_path`` (a zip SB3's
    ``load`` reads) and, for off-policy models, the replay buffer beside it (``<stem>_replay_buffer.pkl``,
    for ``load_replay_buffer``), then raise ``KeyboardInterrupt`` so the caller decides how to exit.
    ``model.load(path)`` + ``load_replay_buffer`` + ``learn(..., reset_num_timesteps=False)`` continues
    the run.

    In the main thread the first Ctrl-C only asks ``learn`` to stop after the current step: a
    ``KeyboardInterrupt`` raised wherever the signal lands can be lost (Python ignores exceptions in
    weakref callbacks and ``__del__``, e.g. the import machinery's), and then training would go on. A
    second Ctrl-C interrupts at once and is saved in the same way.
    """
    stop = _StopRequest()
    previous = None

    def request_stop(signum: int, frame: Any) -> None:
        stop.requested = True
        signal.signal(signal.SIGINT, previous)  # a second Ctrl-C raises KeyboardInterrupt at once

    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, request_stop)
    callback = learn_kwargs.pop("callback", None)
    callbacks = [*(callback if isinstance(callback, list) else [callback] if callback else []), stop]
    interrupt: KeyboardInterrupt | None = None
    try:
        model.learn(callback=callbacks, **learn_kwargs)
    except KeyboardInterrupt as raised:
        interrupt = raised
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if interrupt is None and not stop.requested:
        return model
    model.save(interrupt_path)
    if getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(replay_buffer_path(interrupt_path))
    raise interrupt or KeyboardInterrupt()


def replay_buffer_path(model_path: Path) -> Path:
    """Where :func:`learn_saving_on_interrupt` puts the replay buffer of the model saved at ``model_path``."""
    model_path = Path(model_path)
    return model_path.with_name(f"{model_path.stem}_replay_buffer.pkl")
