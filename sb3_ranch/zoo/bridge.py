"""The RL Zoo bridge: rl_zoo3 2.9's ``ExperimentManager`` and tables made to serve the ranch tasks.

rl_zoo3 has no plugin API (maintainer's answer in DLR-RM/rl-baselines3-zoo #384), so the bridge:

1. registers the algorithm registry's files in rl_zoo3's module-level tables (:func:`register_algorithms`):
   ``ALGOS`` (:func:`sb3_ranch.experiments.algorithms.zoo_algorithms`: ``iddqn`` -> ``IDDQN``, ``ddqn``
   and ``per_ddqn`` -> ``DDQN``, ``dqn`` and ``td3`` -> SB3's), ``HYPERPARAMS_SAMPLER`` and
   ``HYPERPARAMS_CONVERTER`` (optuna search spaces around the paper's values, :mod:`sb3_ranch.zoo.samplers`);
2. replaces ``ExperimentManager`` by :class:`RanchExperimentManager`: hyperparameters come from
   ``zoo_hparams/<algo>.yml`` through the safe loader (:mod:`sb3_ranch.experiments.hparams`, nothing is
   ``eval``-ed), and for the ranch ids (:data:`sb3_ranch.tasks.ENV_IDS`) ``create_envs`` builds the
   parameter-sharing vector env ``sb3_ranch.envs.make_vec_env``; the env gets a ``VecMonitor`` writing
   ``<run>/0.monitor.csv`` (one row per robot-episode) for ``rl_zoo3.plots``, and training adds
   :class:`~sb3_ranch.experiments.callbacks.TaskMetricsCallback` (``rollout/team_return``, ``task/*``);
3. corrects the callback frequencies: one vec-env step of a ranch env is ``n_envs x n_robots`` SB3
   timesteps, but rl_zoo3 divides ``--eval-freq`` / ``--save-freq`` (and the optuna evaluation interval)
   by ``n_envs`` only, so evaluations and checkpoints would come ``n_robots`` times too rarely;
4. parses ``-params`` / ``--env-kwargs`` values with ``yaml.safe_load`` (:class:`SafeStoreDict`) instead
   of rl_zoo3's ``eval``.

The command line that puts these in place for one call is :mod:`sb3_ranch.zoo.cli`.
"""

from __future__ import annotations

import argparse
import re
from typing import Any

import yaml
from rl_zoo3.exp_manager import ExperimentManager
from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER
from rl_zoo3.utils import ALGOS
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from sb3_ranch.envs.vector import make_vec_env
from sb3_ranch.experiments.algorithms import zoo_algorithms
from sb3_ranch.experiments.callbacks import TaskMetricsCallback
from sb3_ranch.experiments.env_entry import env_options
from sb3_ranch.experiments.hparams import hparams_path, load_entry
from sb3_ranch.tasks import task_of
from sb3_ranch.zoo.samplers import SEARCH_SPACES

__all__ = ["RanchExperimentManager", "SafeStoreDict", "make_ranch_vec_env", "register_algorithms"]


class RanchExperimentManager(ExperimentManager):
    """rl_zoo3's ``ExperimentManager`` with our safe hyperparameter files, our vector env for the
    ranch ids, and callback frequencies counted in SB3 timesteps (see the module docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if kwargs.get("config") is None and self.algo in zoo_algorithms():
            self.config = str(hparams_path(self.algo))
        self.n_robots = 1
        self.true_n_evaluations: int | None = None

    @property
    def task(self) -> str | None:
        return task_of(self.env_name.gym_id)

    def read_hyperparameters(self) -> tuple[dict[str, Any], dict[str, Any]]:
        if self.algo not in zoo_algorithms():
            return super().read_hyperparameters()
        print(f"Loading hyperparameters from: {self.config} (safe loader)")
        overrides = dict(self.custom_hyperparams or {})
        if self.env_kwargs:  # command line env kwargs update the file's, key by key
            overrides["env_kwargs"] = {**overrides.get("env_kwargs", {}), **self.env_kwargs}
        entry = load_entry(self.algo, self.env_name.gym_id, self.config, overrides)
        hyperparams = entry.zoo_hyperparams()
        if self._eval_env_kwargs_args is None:  # rl_zoo3 forgets the file's env_kwargs for eval envs
            self.eval_env_kwargs = dict(entry.env_kwargs)
        if self.storage and self.study_name and self.trial_id is not None:  # rl_zoo3 skips trial 0
            print("Loading from Optuna study...")
            hyperparams.update(
                with_file_policy_kwargs(
                    self.load_trial(self.storage, self.study_name, self.trial_id), hyperparams
                )
            )
        # plain data (not rl_zoo3's OrderedDict), so config.yml stays readable by yaml.safe_load
        saved = {**entry.raw, "env_kwargs": dict(entry.env_kwargs)}
        return hyperparams, {key: saved[key] for key in sorted(saved)}

    def hyperparameters_optimization(self) -> None:
        """rl_zoo3's study, every trial's sampled ``policy_kwargs`` laid over the file's. The sampler is
        wrapped once for the whole study, not per trial: with ``--n-jobs`` > 1 optuna runs trials in
        threads, and per-trial swaps of the shared table would restore each other's entries out of order."""
        sampler = HYPERPARAMS_SAMPLER[self.algo]
        HYPERPARAMS_SAMPLER[self.algo] = lambda *args: with_file_policy_kwargs(
            sampler(*args), self._hyperparams
        )
        try:
            super().hyperparameters_optimization()
        finally:
            HYPERPARAMS_SAMPLER[self.algo] = sampler

    def _preprocess_hyperparams(self, hyperparams: dict[str, Any]):
        processed = super()._preprocess_hyperparams(hyperparams)
        if self.task is not None:
            self.n_robots = int(self.env_kwargs.get("n_robots", env_options(self.task)["n_robots"]))
        if self.optimize_hyperparameters and self.n_evaluations is not None:
            # rl_zoo3 computes the trial eval interval as n_timesteps / n_evaluations // n_envs calls;
            # scaling n_evaluations by n_robots makes that n_timesteps / n_evaluations timesteps.
            self.true_n_evaluations = self.n_evaluations
            self.n_evaluations = self.n_evaluations * self.n_robots
        return processed

    def create_callbacks(self) -> None:
        # rl_zoo3 turns these timestep counts into callback calls with `// n_envs`; one call is
        # n_envs * n_robots timesteps, and (f // r) // n == f // (r * n) for positive integers.
        if self.eval_freq > 0:
            self.eval_freq = max(self.eval_freq // self.n_robots, 1)
        if self.save_freq > 0:
            self.save_freq = max(self.save_freq // self.n_robots, 1)
        super().create_callbacks()
        if self.task is not None:  # the harness's TensorBoard tags: rollout/team_return, task/*
            self.callbacks.append(TaskMetricsCallback())

    def _create_pruner(self, pruner_method: str):
        n_evaluations = self.n_evaluations
        if self.true_n_evaluations is not None:  # warm-up counted in real evaluations
            self.n_evaluations = self.true_n_evaluations
        try:
            return super()._create_pruner(pruner_method)
        finally:
            self.n_evaluations = n_evaluations

    def create_envs(self, n_envs: int, eval_env: bool = False, no_log: bool = False) -> VecEnv:
        """Our parameter-sharing vec env for the ranch ids; like upstream, training envs (not eval envs,
        not optuna trials) log episodes to ``<save_path>/0.monitor.csv`` for ``rl_zoo3.plots``."""
        if self.task is None:
            return super().create_envs(n_envs, eval_env=eval_env, no_log=no_log)
        env_kwargs = self.eval_env_kwargs if eval_env else self.env_kwargs
        if eval_env or no_log:
            return make_ranch_vec_env(self.task, n_envs, self.seed, env_kwargs)
        env = make_ranch_vec_env(self.task, n_envs, self.seed, env_kwargs, monitor=False)
        # one row per robot-episode; `l` in vec-env steps, so the rows' `l` sum to SB3 timesteps
        filename = f"{self.save_path}/0"
        return VecMonitor(env, filename=filename, info_keywords=("team_return", "is_success"))


def with_file_policy_kwargs(sampled: dict[str, Any], file_hyperparams: dict[str, Any]) -> dict[str, Any]:
    """``sampled`` (a trial's hyperparameters) with its ``policy_kwargs`` laid over the file's: the search
    spaces sample ``policy_kwargs`` whole (the net), and what they do not sample (the features extractor,
    which belongs to the env's observation; optimizer options) stays the file's.

    :param sampled: a trial's hyperparameters (``policy_kwargs`` sampled or absent)
    :param file_hyperparams: the file's resolved hyperparameters
    """
    if "policy_kwargs" not in sampled:
        return sampled
    return {
        **sampled,
        "policy_kwargs": {**file_hyperparams.get("policy_kwargs", {}), **sampled["policy_kwargs"]},
    }


def make_ranch_vec_env(
    task: str, n_envs: int, seed: int | None, env_kwargs: dict[str, Any], monitor: bool = True
) -> VecEnv:
    """``sb3_ranch.envs.make_vec_env`` from zoo-style ``env_kwargs`` (``continuous_actions`` inside).

    :param task: ranch task name
    :param n_envs: games run side by side
    :param seed: seed of the first game
    :param env_kwargs: env keyword arguments
    :param monitor: wrap in an in-memory ``VecMonitor`` (``False``: the caller adds its own)
    """
    kwargs = dict(env_kwargs)
    continuous = bool(kwargs.pop("continuous_actions", False))
    return make_vec_env(
        task, n_envs=n_envs, seed=seed, continuous_actions=continuous, monitor=monitor, **kwargs
    )


def register_algorithms() -> None:
    """Add the registry's files to rl_zoo3's ``ALGOS`` and their search spaces (also for ``dqn``/``td3``,
    whose rl_zoo3 spaces exclude the paper's values) to ``HYPERPARAMS_SAMPLER``, ``HYPERPARAMS_CONVERTER``
    (idempotent; rl_zoo3 imports these dicts by reference, so updating them is enough). A file without a
    search space trains but cannot be optimized."""
    for algo, model_class in zoo_algorithms().items():
        ALGOS[algo] = model_class
        if algo in SEARCH_SPACES:
            HYPERPARAMS_SAMPLER[algo], HYPERPARAMS_CONVERTER[algo] = SEARCH_SPACES[algo]


_SCIENTIFIC = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


class SafeStoreDict(argparse.Action):
    """``key:value`` pairs -> dict, values parsed with ``yaml.safe_load`` (rl_zoo3's ``StoreDict`` uses
    ``eval``), plus ``1e-3``-style numbers, which YAML 1.1 leaves as strings.
    ``-params learning_rate:1e-3 policy_kwargs:"{net_arch: [64, 64]}"``."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        parsed = {}
        for item in values:
            key, sep, value = item.partition(":")
            if not sep or not key:
                parser.error(f"{option_string}: expected key:value, got {item!r}")
            parsed[key] = float(value) if _SCIENTIFIC.fullmatch(value.strip()) else yaml.safe_load(value)
        setattr(namespace, self.dest, parsed)
