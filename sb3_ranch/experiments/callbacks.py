"""Training callbacks: task metrics in TensorBoard, learning curves, checkpoints, Ctrl-C safe saving.

- :class:`TaskMetricsCallback` records, at every episode end, the env's end-of-episode infos as
  ``task/<key>`` means (``completion_time``, ``team_path_length``, ``collisions``, ``coverage``, ...) and
  ``rollout/team_return``; SB3 itself logs ``rollout/ep_rew_mean`` and, from the infos' ``is_success``,
  ``rollout/success_rate``. They are written whenever SB3 dumps its logs (every ``log_interval`` episodes).
- :class:`LearningCurveCallback` runs greedy evaluation episodes every ``eval_freq`` timesteps (and once
  before training) and keeps the points of the learning curve; each point is logged as ``eval/...``.
- :class:`CheckpointCallback` saves a checkpoint every ``checkpoint_freq`` timesteps, between a
  training phase and the next rollout (:mod:`sb3_ranch.experiments.checkpoints` writes it).
- :func:`learn_saving_on_interrupt` runs ``model.learn`` and, on Ctrl-C or SIGTERM, saves (a checkpoint)
  before re-raising ``KeyboardInterrupt``.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback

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
    :param robots_per_timestep: robot transitions in one of the model's timesteps (a joint-transition
        learner's robots, else 1): a point's ``timesteps`` are robot transitions, one axis for every row.
    """

    def __init__(
        self,
        eval_env: ParallelEnv,
        eval_freq: int,
        n_episodes: int,
        seed: int,
        verbose: int = 0,
        robots_per_timestep: int = 1,
    ):
        super().__init__(verbose)
        if eval_freq < 1:
            raise ValueError(f"eval_freq must be >= 1, got {eval_freq}")
        if robots_per_timestep < 1:
            raise ValueError(f"robots_per_timestep must be >= 1, got {robots_per_timestep}")
        self.eval_env, self.eval_freq, self.n_episodes, self.seed = eval_env, eval_freq, n_episodes, seed
        self.robots_per_timestep = robots_per_timestep
        self.curve: list[dict[str, float]] = []
        self._next_eval = 0

    def _evaluate(self) -> None:
        summary = summarize(evaluate(self.eval_env, model_policy(self.model), self.n_episodes, self.seed))
        self.curve.append({"timesteps": float(self.num_timesteps * self.robots_per_timestep), **summary})
        for key in ("team_return", "success_rate", "path_length", "completion_time", "collisions"):
            self.logger.record(f"eval/{key}", summary[key])
        for key in (
            "heading_change_per_m",
            "distinct_targets",
            "heading_to_targets",
        ):  # smoothness, coordination
            if f"task/{key}" in summary:
                self.logger.record(f"eval/{key}", summary[f"task/{key}"])
        self.logger.dump(self.num_timesteps)
        self._next_eval = self.num_timesteps + self.eval_freq

    def state_dict(self) -> dict[str, Any]:
        """The curve so far and the next evaluation's timestep (what a checkpoint keeps)."""
        return {"curve": [dict(point) for point in self.curve], "next_eval": self._next_eval}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue the curve of :meth:`state_dict` (a resumed run).

        :param state: what :meth:`state_dict` returned
        """
        self.curve = [dict(point) for point in state["curve"]]
        self._next_eval = int(state["next_eval"])

    def _on_training_start(self) -> None:
        if not self.curve:
            self._evaluate()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next_eval:
            self._evaluate()
        return True

    def _on_training_end(self) -> None:
        if self.curve[-1]["timesteps"] < self.num_timesteps * self.robots_per_timestep:
            self._evaluate()


class CheckpointCallback(BaseCallback):
    """Calls ``save`` every ``checkpoint_freq`` timesteps, between a training phase and the next rollout.

    At the start of a rollout the last gradient steps are done, so a run resumed from the checkpoint
    continues with the same rollout / training rhythm. The first checkpoint of a resumed run is the next
    multiple of ``checkpoint_freq`` after its timesteps.

    :param checkpoint_freq: timesteps between checkpoints (> 0); a rollout of ``train_freq`` vector steps
        ends first, so checkpoints land up to one rollout after each multiple.
    :param save: writes the checkpoint (e.g. through a
        :class:`~sb3_ranch.experiments.checkpoints.CheckpointStore`).
    """

    def __init__(self, checkpoint_freq: int, save: Callable[[], Path], verbose: int = 0) -> None:
        super().__init__(verbose)
        if checkpoint_freq < 1:
            raise ValueError(f"checkpoint_freq must be >= 1, got {checkpoint_freq}")
        self.checkpoint_freq, self.save = checkpoint_freq, save
        self._next_save = checkpoint_freq

    def _on_training_start(self) -> None:
        self._next_save = (self.num_timesteps // self.checkpoint_freq + 1) * self.checkpoint_freq

    def _on_rollout_start(self) -> None:
        if self.num_timesteps >= self._next_save:
            self.save()
            self._on_training_start()

    def _on_step(self) -> bool:
        return True


class _StopRequest(BaseCallback):
    """Ends ``learn`` at the next step once :attr:`requested` is set (by the signal handler)."""

    def __init__(self) -> None:
        super().__init__()
        self.requested = False

    def _on_step(self) -> bool:
        return not self.requested


def learn_saving_on_interrupt(
    model: BaseAlgorithm, save: Callable[[], Path], **learn_kwargs: Any
) -> BaseAlgorithm:
    """``model.learn(**learn_kwargs)``; on Ctrl-C or SIGTERM call ``save`` (e.g. write a checkpoint), then
    raise ``KeyboardInterrupt`` so the caller decides how to exit.

    In the main thread the first Ctrl-C or SIGTERM only asks ``learn`` to stop after the current step: a
    ``KeyboardInterrupt`` raised wherever the signal lands can be lost (Python ignores exceptions in
    weakref callbacks and ``__del__``, e.g. the import machinery's), and then training would go on. A
    second Ctrl-C interrupts at once and is saved in the same way; further SIGTERMs are ignored until the
    save is done (a scheduler that sends SIGTERM to every process of a job and the parent ``compare``
    that forwards it to its workers both reach a worker).
    """
    stop = _StopRequest()
    previous: dict[int, Any] = {}

    def request_stop(signum: int, frame: Any) -> None:
        stop.requested = True
        signal.signal(signal.SIGINT, previous[signal.SIGINT])  # a second Ctrl-C raises at once
        signal.signal(signal.SIGTERM, signal.SIG_IGN)

    if threading.current_thread() is threading.main_thread():
        previous = {number: signal.signal(number, request_stop) for number in (signal.SIGINT, signal.SIGTERM)}
    callback = learn_kwargs.pop("callback", None)
    callbacks = [*(callback if isinstance(callback, list) else [callback] if callback else []), stop]
    interrupt: KeyboardInterrupt | None = None
    try:
        model.learn(callback=callbacks, **learn_kwargs)
    except KeyboardInterrupt as raised:
        interrupt = raised
    try:
        if interrupt is not None or stop.requested:
            save()
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
    if interrupt is None and not stop.requested:
        return model
    raise interrupt or KeyboardInterrupt()
