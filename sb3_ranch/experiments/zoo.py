"""RL Zoo bridge: ``sb3-ranch zoo train|enjoy|optimize ...`` runs rl_zoo3 2.9 on the ranch tasks.

rl_zoo3 has no plugin API (maintainer's answer in DLR-RM/rl-baselines3-zoo #384), so the bridge:

1. registers our algorithms in rl_zoo3's module-level tables: ``ALGOS`` (``iddqn`` -> ``IDDQN``,
   ``ddqn`` and ``per_ddqn`` -> ``DDQN``; ``dqn`` and ``td3`` are rl_zoo3's own), ``HYPERPARAMS_SAMPLER``
   and ``HYPERPARAMS_CONVERTER`` (optuna search spaces around the paper's values);
2. runs rl_zoo3's own ``train()`` with :class:`RanchExperimentManager` in place of ``ExperimentManager``:
   hyperparameters come from ``zoo_hparams/<algo>.yml`` through the safe loader
   (:mod:`sb3_ranch.experiments.hparams`, nothing is ``eval``-ed), and for the ranch ids
   (:data:`sb3_ranch.registration.ENV_IDS`) ``create_envs`` builds the parameter-sharing vector env
   ``sb3_ranch.envs.make_vec_env``; ``-params`` / ``--env-kwargs`` values are parsed with
   ``yaml.safe_load`` instead of rl_zoo3's ``eval``;
3. corrects the callback frequencies: one vec-env step of a ranch env is ``n_envs x n_robots`` SB3
   timesteps, but rl_zoo3 divides ``--eval-freq`` / ``--save-freq`` (and the optuna evaluation interval)
   by ``n_envs`` only, so evaluations and checkpoints would come ``n_robots`` times too rarely;
4. ``enjoy`` on a ranch id runs our own loop (rl_zoo3's loop assumes one SB3 env per game).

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
from stable_baselines3.common.vec_env import VecEnv

from sb3_ranch.experiments.hparams import ALGO_NAMES, HyperparamError, env_options, hparams_path, load_entry
from sb3_ranch.registration import ENV_IDS, task_of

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
#: optuna net architectures (the paper's 32 x 32 first)
NET_ARCHS = {"tiny": [32, 32], "small": [64, 64], "medium": [256, 256]}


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

    def _create_pruner(self, pruner_method: str):
        n_evaluations = self.n_evaluations
        if self.true_n_evaluations is not None:  # warm-up counted in real evaluations
            self.n_evaluations = self.true_n_evaluations
        try:
            return super()._create_pruner(pruner_method)
        finally:
            self.n_evaluations = n_evaluations

    def create_envs(self, n_envs: int, eval_env: bool = False, no_log: bool = False) -> VecEnv:
        if self.task is None:
            return super().create_envs(n_envs, eval_env=eval_env, no_log=no_log)
        return make_ranch_vec_env(
            self.task, n_envs, self.seed, self.eval_env_kwargs if eval_env else self.env_kwargs
        )


def make_ranch_vec_env(task: str, n_envs: int, seed: int | None, env_kwargs: dict[str, Any]) -> VecEnv:
    """``sb3_ranch.envs.make_vec_env`` from zoo-style ``env_kwargs`` (``continuous_actions`` inside).

    :param task: ranch task name
    :param n_envs: games run side by side
    :param seed: seed of the first game
    :param env_kwargs: env keyword arguments
    """
    from sb3_ranch.envs import make_vec_env

    kwargs = dict(env_kwargs)
    continuous = bool(kwargs.pop("continuous_actions", False))
    return make_vec_env(task, n_envs=n_envs, seed=seed, continuous_actions=continuous, **kwargs)


# ----- optuna search spaces --------------------------------------------------------------------------
def convert_ddqn_params(params: dict[str, Any]) -> dict[str, Any]:
    """optuna trial params -> constructor kwargs (``HYPERPARAMS_CONVERTER`` for ddqn/per_ddqn/iddqn).

    :param params: ``trial.params`` as sampled by :func:`sample_ddqn_params`
    """
    kwargs = {k: v for k, v in params.items() if k not in ("one_minus_gamma", "batch_size_pow", "net_arch")}
    kwargs["gamma"] = 1.0 - params["one_minus_gamma"]
    kwargs["batch_size"] = 2 ** params["batch_size_pow"]
    kwargs["gradient_steps"] = params["train_freq"]  # one gradient step per collected vec-env step
    kwargs["policy_kwargs"] = {"net_arch": list(NET_ARCHS[params["net_arch"]])}
    return kwargs


def sample_ddqn_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """Search space around the paper's values (gamma 0.9, lr 0.006, batch 128, tau 0.01, interval 2,
    32 x 32), all of which lie inside it (``HYPERPARAMS_SAMPLER`` signature of rl_zoo3).

    :param trial: the optuna trial
    :param n_actions: unused (discrete actions)
    :param n_envs: unused
    :param additional_args: unused
    """
    params = {
        "one_minus_gamma": trial.suggest_float("one_minus_gamma", 0.005, 0.2, log=True),
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 1e-2, log=True),
        "batch_size_pow": trial.suggest_int("batch_size_pow", 5, 8),
        "tau": trial.suggest_float("tau", 1e-3, 1.0, log=True),
        "target_update_interval": trial.suggest_int("target_update_interval", 1, 1000, log=True),
        "train_freq": trial.suggest_int("train_freq", 1, 4),
        "exploration_fraction": trial.suggest_float("exploration_fraction", 0.05, 0.5),
        "exploration_final_eps": trial.suggest_float("exploration_final_eps", 0.0, 0.2),
        "net_arch": trial.suggest_categorical("net_arch", list(NET_ARCHS)),
    }
    return convert_ddqn_params(params)


#: IDDQN's TS-buffer constants searched on top of the DDQN space (paper: admission ratio 0.7)
_TS_SEARCH = ("admission_ratio", "balance_weight", "ts_size")


def convert_iddqn_params(params: dict[str, Any]) -> dict[str, Any]:
    """:func:`convert_ddqn_params` plus the TS-buffer constants moved into ``replay_buffer_kwargs``.

    :param params: ``trial.params`` as sampled by :func:`sample_iddqn_params`
    """
    kwargs = convert_ddqn_params({k: v for k, v in params.items() if k not in _TS_SEARCH})
    kwargs["replay_buffer_kwargs"] = {k: params[k] for k in _TS_SEARCH if k in params}
    return kwargs


def sample_iddqn_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """:func:`sample_ddqn_params` plus TS admission ratio, balance weight z (eq. 6) and TS size K.

    :param trial: the optuna trial
    :param n_actions: unused (discrete actions)
    :param n_envs: unused
    :param additional_args: unused
    """
    sample_ddqn_params(trial, n_actions, n_envs, additional_args)
    trial.suggest_float("admission_ratio", 0.3, 1.0)
    trial.suggest_float("balance_weight", 0.0, 1.0)
    trial.suggest_categorical("ts_size", [64, 128, 256, 512])
    return convert_iddqn_params(dict(trial.params))


def register_algorithms() -> None:
    """Add our algorithms to rl_zoo3's ``ALGOS``, ``HYPERPARAMS_SAMPLER``, ``HYPERPARAMS_CONVERTER``
    (idempotent; rl_zoo3 imports these dicts by reference, so updating them is enough)."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER
    from rl_zoo3.utils import ALGOS

    from sb3_ranch.experiments.hparams import algorithm_class

    for algo in ("iddqn", "ddqn", "per_ddqn"):
        try:
            ALGOS[algo] = algorithm_class(algo)
        except (ImportError, AttributeError):  # an algorithm missing from this install: not offered
            continue
        HYPERPARAMS_SAMPLER[algo] = sample_iddqn_params if algo == "iddqn" else sample_ddqn_params
        HYPERPARAMS_CONVERTER[algo] = convert_iddqn_params if algo == "iddqn" else convert_ddqn_params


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

    if storage.endswith(".log") or study_name is None:
        return  # journal files and unnamed studies are left to rl_zoo3
    for attempt in range(attempts):
        try:
            optuna.create_study(
                storage=storage, study_name=study_name, load_if_exists=True, direction="maximize"
            )
            return
        except Exception:  # sqlalchemy IntegrityError/ProgrammingError from the schema race
            if attempt == attempts - 1:
                raise
            time.sleep(0.5 * (attempt + 1))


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
        storage = _option(rest, "--storage")
        if storage is not None:
            prepare_study(storage, _option(rest, "--study-name"))
    try:
        with _rl_zoo_patched([f"sb3-ranch zoo {command}", *rest]):
            _check_env_id(_option(rest, "--env"))
            if command == "enjoy" and task_of(_option(rest, "--env") or "") is not None:
                from sb3_ranch.experiments.zoo_enjoy import enjoy_ranch

                enjoy_ranch(rest)
            elif command == "enjoy":
                import rl_zoo3.enjoy

                rl_zoo3.enjoy.enjoy()
            else:
                import rl_zoo3.train

                rl_zoo3.train.train()
    except HyperparamError as error:  # a bad file or override: one line, not a traceback
        print(f"sb3-ranch zoo {command}: error: {error}", file=sys.stderr)
        return 2
    return 0


def _check_env_id(env_id: str | None) -> None:
    import gymnasium as gym

    if env_id is not None and env_id not in gym.registry:
        raise HyperparamError(
            f"--env {env_id!r} is not a registered gymnasium id; ours: {', '.join(ENV_IDS)}"
        )


if __name__ == "__main__":
    raise SystemExit(main())
