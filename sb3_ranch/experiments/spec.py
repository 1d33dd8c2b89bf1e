"""What a run is: the :class:`RunSpec` a user or a preset asks for, and the :class:`ResolvedRun` it is
made of, worked out once by :func:`resolve_run`.

Resolving a spec reads its comparison row (:mod:`sb3_ranch.experiments.algorithms`), merges the row's
overrides, the spec's hyperparameters and env kwargs onto the entry of ``zoo_hparams/<algo>.yml`` for the
task's gymnasium id, validates the result (:mod:`sb3_ranch.experiments.hparams`) and picks the algorithm
class. Everything downstream (training, evaluation, the result record, the grid's check for finished
runs) reads the resolved run and looks nothing up again::

    RunSpec --resolve_run--> ResolvedRun --execute_run--> result.json
             (row, file,      (model_class, entry,
              overrides)       env_kwargs, eval env)

A heuristic row resolves to no model class and no hyperparameters; its env kwargs are checked against
the env's constructor like a file's ``env_kwargs``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from pettingzoo import ParallelEnv
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.experiments.algorithms import get_algorithm, trains_on_joint_env
from sb3_ranch.experiments.env_entry import check_env_kwargs, env_options
from sb3_ranch.experiments.hparams import (
    HyperparamEntry,
    hparams_path,
    load_entry,
    merge_overrides,
    read_file,
)
from sb3_ranch.tasks import env_id_of

#: evaluation episodes of seed ``s`` use env seeds ``EVAL_SEED_OFFSET + 1000 s + i``: never a training seed,
#: and the same episodes for every row, so rows are compared on identical starts.
EVAL_SEED_OFFSET = 1_000_000


def robots_per_timestep(algorithm: str, task: str, env_kwargs: Mapping[str, Any]) -> int:
    """Robot transitions in one SB3 timestep of a row: a copy's robots for the rows that learn from joint
    transitions (VDN, QMIX, MATD3), else 1.

    :param algorithm: a row
    :param task: one of :data:`sb3_ranch.tasks.TASKS`
    :param env_kwargs: a run's or preset's env kwargs (``n_robots`` there wins over the row's file,
        then the env's default)
    """
    spec = get_algorithm(algorithm)
    if spec.model_class is None or spec.hparams_key is None or not trains_on_joint_env(spec.model_class):
        return 1
    if "n_robots" in env_kwargs:
        return int(env_kwargs["n_robots"])
    file_kwargs = read_file(hparams_path(spec.hparams_key)).get(env_id_of(task), {}).get("env_kwargs", {})
    return int(file_kwargs.get("n_robots", env_options(task)["n_robots"]))


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines one run; a finished run is reused only if its stored spec is equal.

    Picklable (it is sent to worker processes and Ray tasks); treat its dicts as read-only.

    :param algorithm: comparison row (``sb3_ranch.experiments.algorithms``).
    :param task: ``patrol``, ``interception`` or ``herding``.
    :param seed: training seed (env and algorithm).
    :param n_timesteps: training budget in SB3 timesteps.
    :param eval_episodes: greedy episodes of the final evaluation.
    :param eval_freq: timesteps between learning-curve evaluations (0: none).
    :param curve_episodes: episodes per learning-curve evaluation.
    :param env_kwargs: env keyword arguments set on top of the hyperparameter file's.
    :param hyperparameters: hyperparameter overrides on top of the file's (after the row's own).
    :param checkpoint_freq: timesteps between checkpoints (0: only the final model).
    :param n_trajectories: evaluation episodes whose robot trajectories are kept.
    :param hparams_path: hyperparameter file (``None``: ``zoo_hparams/<algo>.yml``).
    """

    algorithm: str
    task: str
    seed: int
    n_timesteps: int
    eval_episodes: int
    eval_freq: int = 0
    curve_episodes: int = 3
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparameters: dict[str, Any] = field(default_factory=dict)
    checkpoint_freq: int = 0
    n_trajectories: int = 1
    hparams_path: str | None = None

    @property
    def run_id(self) -> str:
        """``<task>/<row>/seed_<s>``: the run's folder below ``OUT/runs``."""
        return f"{self.task}/{self.algorithm}/seed_{self.seed}"

    @property
    def tensorboard_name(self) -> str:
        """TensorBoard run name ``<task>_<row>_seed<s>``; SB3 appends ``_<n>`` to its folder."""
        return f"{self.task}_{self.algorithm}_seed{self.seed}"

    @property
    def eval_seed(self) -> int:
        """Seed of the first evaluation episode."""
        return EVAL_SEED_OFFSET + 1000 * self.seed

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data (mappings as dicts)."""
        return json.loads(json.dumps(asdict(self)))  # tuples -> lists, as they come back from a result file


@dataclass(frozen=True)
class ResolvedRun:
    """A run with everything it is made from worked out (:func:`resolve_run`); picklable like its spec.

    :param spec: the run as asked for.
    :param model_class: the SB3 algorithm class (``None``: the scripted heuristic).
    :param entry: the validated hyperparameters (file <- row overrides <- spec); ``None`` for the heuristic.
    :param env_kwargs: the env's validated keyword arguments, ``continuous_actions`` included.
    :param controller: the scripted row's controller (``AlgorithmSpec.controller``).
    """

    spec: RunSpec
    model_class: type[BaseAlgorithm] | None
    entry: HyperparamEntry | None
    env_kwargs: Mapping[str, Any]
    controller: str = "heuristic"

    @property
    def is_heuristic(self) -> bool:
        """True for the scripted controller (nothing to train)."""
        return self.model_class is None

    @property
    def robots_per_timestep(self) -> int:
        """Robot transitions in one of the model's timesteps (:func:`robots_per_timestep` of the resolved
        env kwargs: without ``n_robots`` there, the env's default)."""
        env_kwargs = {"n_robots": env_options(self.spec.task)["n_robots"], **self.env_kwargs}
        return robots_per_timestep(self.spec.algorithm, self.spec.task, env_kwargs)

    @property
    def continuous_actions(self) -> bool:
        """The env's action mode (``Box`` for TD3, ``Discrete(9)`` otherwise)."""
        return bool(self.env_kwargs.get("continuous_actions", False))

    def inputs(self) -> dict[str, Any]:
        """What the run is made from besides its spec, exactly as ``result.json`` stores it: the resolved
        hyperparameters (``None`` for the heuristic) and env kwargs. A finished run whose inputs differ
        (an edited YAML file) is stale."""
        record = {
            "hyperparameters": None if self.entry is None else self.entry.raw,
            "env_kwargs": self.env_kwargs,
        }
        return json.loads(json.dumps(record, default=dict))  # tuples -> lists, as read back from a file

    def make_eval_env(self, render_mode: str | None = None) -> ParallelEnv:
        """A ``ParallelEnv`` of the run's task with the training env's kwargs (and action mode).

        :param render_mode: ``None``, ``"rgb_array"`` or ``"human"``
        """
        return make_parallel_env(self.spec.task, render_mode=render_mode, **self.env_kwargs)


def resolve_run(spec: RunSpec) -> ResolvedRun:
    """Work out a run once: its row, algorithm class, hyperparameters and env kwargs.

    Learners: the task's entry of ``zoo_hparams/<algo>.yml`` (or ``spec.hparams_path``) <- the row's
    overrides <- ``spec.hyperparameters`` <- ``spec.env_kwargs``, validated. Scripted rows: the row's
    ``env_kwargs`` <- ``spec.env_kwargs`` on top of the env defaults, checked like a file's ``env_kwargs``.

    :param spec: the run
    :raises ValueError: an unknown row or task, invalid overrides or env kwargs (naming them)
    """
    row = get_algorithm(spec.algorithm)
    if row.is_heuristic:
        env_kwargs = {**row.overrides.get("env_kwargs", {}), **spec.env_kwargs}
        return ResolvedRun(spec, None, None, check_env_kwargs(spec.task, env_kwargs), row.controller)
    overrides = merge_overrides(dict(row.overrides), dict(spec.hyperparameters))
    if spec.env_kwargs:
        overrides = merge_overrides(overrides, {"env_kwargs": dict(spec.env_kwargs)})
    entry = load_entry(row.hparams_key, env_id_of(spec.task), path=spec.hparams_path, overrides=overrides)
    return ResolvedRun(spec, row.model_class, entry, dict(entry.env_kwargs))
