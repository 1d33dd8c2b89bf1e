"""RL Zoo bridge: ``sb3-ranch zoo train|enjoy|optimize ...`` runs rl_zoo3 2.9 on the ranch tasks.

rl_zoo3 has no plugin API (maintainer's answer in DLR-RM/rl-baselines3-zoo #384), so the bridge:

1. registers our algorithms in rl_zoo3's module-level tables: ``ALGOS`` (``iddqn`` -> ``IDDQN``,
   ``ddqn`` and ``per_ddqn`` -> ``DDQN``; ``dqn`` and ``td3`` are rl_zoo3's own), ``HYPERPARAMS_SAMPLER``
   and ``HYPERPARAMS_CONVERTER`` (optuna search spaces around the paper's values for all five,
   :mod:`sb3_ranch.zoo.samplers`);
2. runs rl_zoo3's own ``train()`` with :class:`RanchExperimentManager` in place of ``ExperimentManager``:
   hyperparameters come from ``zoo_hparams/<algo>.yml`` through the safe loader
   (:mod:`sb3_ranch.experiments.hparams`, nothing is ``eval``-ed), and for the ranch ids
   (:data:`sb3_ranch.registration.ENV_IDS`) ``create_envs`` builds the parameter-sharing vector env
   ``sb3_ranch.envs.make_vec_env``; ``-params`` / ``--env-kwargs`` values are parsed with
   ``yaml.safe_load`` instead of rl_zoo3's ``eval``; the env gets a ``VecMonitor`` writing
   ``<run>/0.monitor.csv`` (one row per robot-episode) for ``rl_zoo3.plots``, and training adds
   :class:`~sb3_ranch.experiments.callbacks.TaskMetricsCallback` (``rollout/team_return``, ``task/*``);
3. corrects the callback frequencies: one vec-env step of a ranch env is ``n_envs x n_robots`` SB3
   timesteps, but rl_zoo3 divides ``--eval-freq`` / ``--save-freq`` (and the optuna evaluation interval)
   by ``n_envs`` only, so evaluations and checkpoints would come ``n_robots`` times too rarely;
4. ``enjoy`` on a ranch id runs our own loop (rl_zoo3's loop assumes one SB3 env per game);
5. bad options end in one line on stderr and exit status 2 (:mod:`sb3_ranch.zoo.errors`).

Distributed sweeps: start ``sb3-ranch zoo optimize --algo iddqn --env RanchHerding-v0 --storage
postgresql://user@host/db --study-name herding-iddqn --n-trials 20`` on every machine; optuna shares the
study through the database (``--max-total-trials`` caps the total over all workers).
"""

from __future__ import annotations

import argparse
import contextlib
import re
import sys
import time
from collections.abc import Iterator, Sequence
from typing import Any

import yaml
from rl_zoo3.exp_manager import ExperimentManager
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from sb3_ranch.experiments.hparams import ALGO_NAMES, HyperparamError, env_options, hparams_path, load_entry
from sb3_ranch.registration import ENV_IDS, task_of
from sb3_ranch.zoo.errors import ZooUsageError, first_line, parser_errors_raise
from sb3_ranch.zoo.samplers import NET_ARCHS, SEARCH_SPACES

__all__ = ["NET_ARCHS", "RanchExperimentManager", "main", "make_ranch_vec_env", "register_algorithms"]

COMMANDS = ("train", "enjoy", "optimize")
USAGE = f"""usage: sb3-ranch zoo {{{",".join(COMMANDS)}}} [options]   (or: python -m sb3_ranch.zoo ...)

  train     rl_zoo3 train with zoo_hparams/<algo>.yml (sb3-ranch zoo train --help for every option)
  optimize  rl_zoo3 train -optimize (optuna); share --storage URL and --study-name across machines
  enjoy     run a trained policy and print per-robot episode statistics

ids: {", ".join(ENV_IDS)}; algorithms: {", ".join(ALGO_NAMES)}
  sb3-ranch zoo train --algo iddqn --env RanchHerding-v0 -n 30000 --eval-freq 3000 -f logs
  sb3-ranch zoo optimize --algo iddqn --env RanchHerding-v0 -n 30000 --n-trials 10 \\
      --storage postgresql://user@db-host/optuna --study-name herding-iddqn
  sb3-ranch zoo enjoy --algo iddqn --env RanchHerding-v0 -f logs -n 2000"""


class RanchExperimentManager(ExperimentManager):
    """rl_zoo3's ``ExperimentManager`` with our safe hyperparameter files, our vector env for the
    ranch ids, and callback frequencies counted in SB3 timesteps (see the module docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if kwargs.get("config") is None and self.algo in ALGO_NAMES:
            self.config = str(hparams_path(self.algo))
        self.n_robots = 1
        self.true_n_evaluations: int | None = None

    @property
    def task(self) -> str | None:
        return task_of(self.env_name.gym_id)

    def read_hyperparameters(self) -> tuple[dict[str, Any], dict[str, Any]]:
        if self.algo not in ALGO_NAMES:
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
            hyperparams.update(self.load_trial(self.storage, self.study_name, self.trial_id))
        # plain data (not rl_zoo3's OrderedDict), so config.yml stays readable by yaml.safe_load
        saved = {**entry.raw, "env_kwargs": dict(entry.env_kwargs)}
        return hyperparams, {key: saved[key] for key in sorted(saved)}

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
            from sb3_ranch.experiments.callbacks import TaskMetricsCallback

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
    from sb3_ranch.envs import make_vec_env

    kwargs = dict(env_kwargs)
    continuous = bool(kwargs.pop("continuous_actions", False))
    return make_vec_env(
        task, n_envs=n_envs, seed=seed, continuous_actions=continuous, monitor=monitor, **kwargs
    )


def register_algorithms() -> None:
    """Add our algorithms to rl_zoo3's ``ALGOS`` and our search spaces (also for ``dqn``/``td3``, whose
    rl_zoo3 spaces exclude the paper's values) to ``HYPERPARAMS_SAMPLER``, ``HYPERPARAMS_CONVERTER``
    (idempotent; rl_zoo3 imports these dicts by reference, so updating them is enough)."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER
    from rl_zoo3.utils import ALGOS

    from sb3_ranch.experiments.hparams import algorithm_class

    for algo, (sampler, converter) in SEARCH_SPACES.items():
        try:
            ALGOS[algo] = algorithm_class(algo)
        except (ImportError, AttributeError):  # an algorithm missing from this install: not offered
            continue
        HYPERPARAMS_SAMPLER[algo], HYPERPARAMS_CONVERTER[algo] = sampler, converter


# ----- command line ----------------------------------------------------------------------------------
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


@contextlib.contextmanager
def _rl_zoo_patched(argv: Sequence[str]) -> Iterator[None]:
    """rl_zoo3's scripts read ``sys.argv`` and module globals: point them at our classes for the call."""
    import rl_zoo3.enjoy
    import rl_zoo3.train

    import sb3_ranch.registration  # noqa: F401  (the ids must be in gymnasium's registry)

    saved = (sys.argv, rl_zoo3.train.ExperimentManager, rl_zoo3.train.StoreDict, rl_zoo3.enjoy.StoreDict)
    sys.argv = list(argv)
    rl_zoo3.train.ExperimentManager = RanchExperimentManager
    rl_zoo3.train.StoreDict = rl_zoo3.enjoy.StoreDict = SafeStoreDict
    try:
        with parser_errors_raise():
            yield
    finally:
        sys.argv, rl_zoo3.train.ExperimentManager, rl_zoo3.train.StoreDict, rl_zoo3.enjoy.StoreDict = saved


def _option(argv: Sequence[str], *names: str) -> str | None:
    """Value of the first of ``names`` in ``argv`` (``--name value`` or ``--name=value``)."""
    for i, item in enumerate(argv):
        for name in names:
            if item == name and i + 1 < len(argv):
                return argv[i + 1]
            if item.startswith(name + "="):
                return item.split("=", 1)[1]
    return None


def prepare_study(storage: str, study_name: str | None, attempts: int = 5) -> None:
    """Create the optuna study (and the schema) once, retrying: several workers starting together
    against a fresh PostgreSQL database race on ``CREATE TABLE``; the loser just retries.

    :param storage: optuna storage URL (``sqlite:///...``, ``postgresql://...``) or ``*.log`` journal file
    :param study_name: study shared by the workers
    :param attempts: tries before giving up
    """
    import optuna
    from sqlalchemy.exc import ArgumentError

    if storage.endswith(".log"):
        return  # journal files are left to rl_zoo3
    _check_storage_url(storage)
    if study_name is None:
        return  # unnamed studies are left to rl_zoo3
    for attempt in range(attempts):
        try:
            optuna.create_study(
                storage=storage, study_name=study_name, load_if_exists=True, direction="maximize"
            )
            return
        except ArgumentError as error:  # a URL sqlalchemy parses but cannot use: no retry helps
            raise ZooUsageError(f"--storage {storage!r}: {first_line(error)}") from error
        except Exception as error:  # sqlalchemy IntegrityError/ProgrammingError from the schema race
            if attempt == attempts - 1:
                raise ZooUsageError(f"--storage {storage!r}: {first_line(error)}") from error
            time.sleep(0.5 * (attempt + 1))


def _check_storage_url(storage: str) -> None:
    """Parse ``storage`` and load its database driver without connecting (one line if it fails)."""
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError

    try:
        make_url(storage).get_dialect()
    except (ArgumentError, ImportError) as error:  # NoSuchModuleError is an ArgumentError
        raise ZooUsageError(
            f"--storage {storage!r} is not a usable database URL ({first_line(error)}); "
            "e.g. sqlite:///study.db, postgresql://user@host/db or a journal file study.log"
        ) from error


def main(argv: Sequence[str] | None = None) -> int:
    """``sb3-ranch zoo {train,enjoy,optimize} [rl_zoo3 train/enjoy options]``.

    ``optimize`` is ``train -optimize`` (with ``--no-optim-plots`` unless ``--optim-plots`` is given).

    :param argv: arguments after ``zoo`` (default ``sys.argv[1:]``)
    :return: process exit status
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] in (["-h"], ["--help"]):
        print(USAGE)
        return 0
    if not argv or argv[0] not in COMMANDS:
        print(USAGE, file=sys.stderr)
        return 2
    command, rest = argv[0], argv[1:]
    register_algorithms()
    if command == "optimize":
        rest = ["-optimize", *rest] if "-optimize" not in rest else rest
        if "--optim-plots" in rest:
            rest.remove("--optim-plots")
        elif "--no-optim-plots" not in rest:
            rest.append("--no-optim-plots")
    try:
        if command == "optimize" and (storage := _option(rest, "--storage")) is not None:
            prepare_study(storage, _option(rest, "--study-name"))
        with _rl_zoo_patched([f"sb3-ranch zoo {command}", *rest]):
            _check_env_id(_option(rest, "--env"))
            _run(command, rest)
    except (HyperparamError, ZooUsageError) as error:  # a bad option or file: one line, no traceback
        print(f"sb3-ranch zoo {command}: error: {error}", file=sys.stderr)
        return 2
    return 0


def _run(command: str, rest: list[str]) -> None:
    """Our enjoy loop for the ranch ids (and for ``enjoy --help`` without a foreign ``--env``),
    else rl_zoo3's ``enjoy()`` / ``train()``."""
    env_id = _option(rest, "--env")
    asks_help = "-h" in rest or "--help" in rest
    if command == "enjoy" and (task_of(env_id or "") is not None or (asks_help and env_id is None)):
        from sb3_ranch.experiments.zoo_enjoy import enjoy_ranch

        enjoy_ranch(rest)
    elif command == "enjoy":
        import rl_zoo3.enjoy

        rl_zoo3.enjoy.enjoy()
    else:
        import rl_zoo3.train

        rl_zoo3.train.train()


def _check_env_id(env_id: str | None) -> None:
    import gymnasium as gym

    if env_id is not None and env_id not in gym.registry:
        raise HyperparamError(
            f"--env {env_id!r} is not a registered gymnasium id; ours: {', '.join(ENV_IDS)}"
        )


if __name__ == "__main__":
    raise SystemExit(main())
