"""Safe loader for the RL-Zoo-format hyperparameter files ``zoo_hparams/<algo>.yml``.

Each file maps gymnasium ids (``RanchPatrol-v0``, ``RanchInterception-v0``, ``RanchHerding-v0``, see
:mod:`sb3_ranch.registration`) to hyperparameters, like rl_zoo3's ``hyperparams/<algo>.yml`` but
without Python expressions (rl_zoo3 ``eval``\\ s ``policy_kwargs: "dict(net_arch=[64, 64])"``):

- files are read with ``yaml.safe_load`` only; no string is ever evaluated or imported, classes are
  picked by name from whitelists (``replay_buffer_class: PrioritizedReplayBuffer``,
  ``policy_kwargs.activation_fn: relu``, ``policy_kwargs.optimizer_class: adam``);
- unknown keys raise :class:`HyperparamError` (a ``ValueError``) naming every one of them, also inside
  ``policy_kwargs``, ``replay_buffer_kwargs``, ``target_update_kwargs`` and ``env_kwargs``;
- types and ranges are checked (YAML 1.1 reads ``1e5`` as a string: write ``100000``);
- zoo keys (``n_timesteps``, ``n_envs``, ``env_kwargs``, ``noise_type``, ``noise_std``) are kept apart
  from the constructor kwargs, which are converted (``train_freq: [4, step]`` -> tuple, TD3 noise ->
  ``action_noise``).

API: ``load_hparams(algo, env_id, path=None, overrides=None, n_actions=2) -> dict`` gives constructor
kwargs for ``algorithm_class(algo)(env=vec_env, **kwargs)`` (``policy`` included);
``load_entry(...) -> HyperparamEntry`` adds ``n_timesteps``, ``n_envs`` (games, each of ``n_robots``
robots) and ``env_kwargs``; ``parse_entry(algo, env_id, mapping)`` validates an in-memory mapping;
``HPARAMS_DIR`` (env var ``SB3_RANCH_HPARAMS_DIR`` overrides it; presets follow it), ``hparams_path``.
The files and their classes are the algorithm registry's
(:func:`sb3_ranch.experiments.algorithms.hparams_files`).
``overrides`` (a preset, the zoo's ``-params``) are merged onto the file's entry before validation:
nested mappings key by key (an ablation sets one ``replay_buffer_kwargs`` switch), other values replaced.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.algos.target_update import AdaptiveTargetUpdateConfig
from sb3_ranch.buffers import PrioritizedReplayBuffer, TSValueReplayBuffer
from sb3_ranch.buffers.config import TSValueConfig
from sb3_ranch.experiments._hparam_checks import (
    _NOISE_TYPES,
    _SCALARS,
    HyperparamError,
    _as_mapping,
    _check_by_default,
    _checked_options,
    _constructor_defaults,
    _dataclass_defaults,
    _pick,
    _policy_kwargs,
    _reject_unknown,
    _train_freq,
)
from sb3_ranch.experiments.algorithms import hparams_files
from sb3_ranch.experiments.env_entry import (
    check_action_mode,
    entity_extractor,
    match_shaping_gamma,
    parse_env_kwargs,
)


def _hparams_dir() -> Path:
    """``$SB3_RANCH_HPARAMS_DIR``, else the checkout's top-level ``zoo_hparams/`` (source / editable install),
    else the copy a wheel installs as ``sb3_ranch/zoo_hparams/`` (pyproject.toml maps it there)."""
    if "SB3_RANCH_HPARAMS_DIR" in os.environ:
        return Path(os.environ["SB3_RANCH_HPARAMS_DIR"])
    checkout = Path(__file__).resolve().parents[2] / "zoo_hparams"
    return checkout if checkout.is_dir() else Path(__file__).resolve().parents[1] / "zoo_hparams"


#: the hyperparameter files; presets are in its ``presets/`` folder
HPARAMS_DIR = _hparams_dir()
#: keys read by the zoo / runner, not passed to the algorithm's constructor
ZOO_KEYS = frozenset({"n_timesteps", "n_envs", "env_kwargs", "noise_type", "noise_std"})
#: constructor arguments that belong to the caller, never to a hyperparameter file
RESERVED_KEYS = {
    "env": "the env is built by the runner / zoo",
    "seed": "pass the seed on the command line",
    "verbose": "pass verbosity on the command line",
    "device": "pass the device on the command line",
    "tensorboard_log": "pass the TensorBoard folder on the command line",
    "_init_setup_model": "internal SB3 argument",
    "action_noise": "use noise_type and noise_std",
}
#: replay buffer arguments set by SB3 / the algorithm (the buffer's seed comes from the algorithm's)
_BUFFER_RESERVED = frozenset(
    {"buffer_size", "observation_space", "action_space", "device", "n_envs", "optimize_memory_usage", "seed"}
)


def replay_buffer_classes() -> dict[str, type]:
    """The whitelist of ``replay_buffer_class`` names."""
    classes = (ReplayBuffer, PrioritizedReplayBuffer, TSValueReplayBuffer)
    return {cls.__name__: cls for cls in classes}


def algorithm_class(algo: str) -> type[BaseAlgorithm]:
    """The algorithm class behind a file name (``iddqn`` -> ``IDDQN``, ``per_ddqn`` -> ``DDQN``, ...), as
    the algorithm registry binds them.

    :param algo: a file stem of :func:`~sb3_ranch.experiments.algorithms.hparams_files`
    :return: the class
    """
    table = hparams_files()
    if algo not in table:
        raise HyperparamError(f"algo must be one of {', '.join(table)}, got {algo!r}")
    return table[algo]


def buffer_options(buffer_cls: type) -> dict[str, Any]:
    """The ``replay_buffer_kwargs`` a buffer class takes, with their defaults (the TS buffer: its config's).

    :param buffer_cls: one of :func:`replay_buffer_classes`
    """
    options = {k: v for k, v in _constructor_defaults(buffer_cls).items() if k not in _BUFFER_RESERVED}
    if issubclass(buffer_cls, TSValueReplayBuffer):
        options.update(_dataclass_defaults(TSValueConfig))
    return options


def _buffer_kwargs(value: Any, buffer_cls: type) -> dict[str, Any]:
    """Checked ``replay_buffer_kwargs``; the TS buffer takes its config's fields (validated right away)."""
    is_ts_buffer = issubclass(buffer_cls, TSValueReplayBuffer)
    kwargs = _checked_options("replay_buffer_kwargs", value, buffer_options(buffer_cls))
    if is_ts_buffer:
        try:
            TSValueConfig(**{k: v for k, v in kwargs.items() if k in TSValueConfig.__dataclass_fields__})
        except ValueError as error:
            raise HyperparamError(f"replay_buffer_kwargs: {error}") from error
    return kwargs


def target_update_options() -> dict[str, Any]:
    """IDDQN's ``target_update_kwargs`` with their defaults."""
    return _dataclass_defaults(AdaptiveTargetUpdateConfig)


def default_buffer_class(algo: str) -> type:
    """The buffer an algorithm builds when ``replay_buffer_class`` is not given."""
    is_iddqn = issubclass(algorithm_class(algo), IDDQN)
    return replay_buffer_classes()["TSValueReplayBuffer" if is_iddqn else "ReplayBuffer"]


@dataclass(frozen=True)
class HyperparamEntry:
    """One validated entry of a hyperparameter file.

    :param algo: file stem (``iddqn`` for ``iddqn.yml``)
    :param env_id: gymnasium id the entry is keyed by
    :param n_timesteps: SB3 timesteps to train (one vec-env step of the ranch envs is
        ``n_envs * n_robots`` timesteps)
    :param n_envs: copies of the game run side by side (each has ``n_robots`` robots)
    :param env_kwargs: keyword arguments of ``sb3_ranch.envs.make_vec_env`` / the PettingZoo env
    :param model_kwargs: converted constructor kwargs, without ``action_noise``
    :param noise_type: ``"normal"``, ``"ornstein-uhlenbeck"`` or ``None`` (TD3 exploration)
    :param noise_std: standard deviation of that noise
    :param raw: the validated entry as plain YAML data (what ``config.yml`` stores)
    :param derived: values the loader filled in from others, as ``{dotted key: the key it followed}``
        (``{"env_kwargs.shaping_gamma": "gamma"}`` for a shaped reward whose file leaves it out)
    """

    algo: str
    env_id: str
    n_timesteps: int
    n_envs: int
    env_kwargs: dict[str, Any]
    model_kwargs: dict[str, Any]
    noise_type: str | None
    noise_std: float
    raw: dict[str, Any]
    derived: Mapping[str, str] = field(default_factory=dict)

    def constructor_kwargs(self, n_actions: int = 2) -> dict[str, Any]:
        """Fresh constructor kwargs including ``action_noise`` (ranch continuous actions: ``n_actions=2``).

        :param n_actions: action dimension for the noise object
        """
        kwargs = {k: dict(v) if isinstance(v, dict) else v for k, v in self.model_kwargs.items()}
        if self.noise_type is not None:
            noise_cls = NormalActionNoise if self.noise_type == "normal" else OrnsteinUhlenbeckActionNoise
            kwargs["action_noise"] = noise_cls(np.zeros(n_actions), self.noise_std * np.ones(n_actions))
        return kwargs

    def zoo_hyperparams(self) -> dict[str, Any]:
        """The mapping rl_zoo3's ``ExperimentManager`` expects from ``read_hyperparameters`` (objects
        already resolved, so rl_zoo3 finds no string to ``eval``)."""
        zoo = {"n_timesteps": self.n_timesteps, "n_envs": self.n_envs, **self.constructor_kwargs()}
        zoo.pop("action_noise", None)
        if self.env_kwargs:
            zoo["env_kwargs"] = dict(self.env_kwargs)
        if self.noise_type is not None:
            zoo.update(noise_type=self.noise_type, noise_std=self.noise_std)
        return zoo


def merge_overrides(entry: Mapping[str, Any], overrides: Mapping[str, Any] | None) -> dict[str, Any]:
    """``entry`` with ``overrides`` applied (nested mappings merged key by key, other values replaced)."""
    merged = dict(entry)
    for key, value in (overrides or {}).items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged


def parse_entry(algo: str, env_id: str, mapping: Mapping[str, Any]) -> HyperparamEntry:
    """Validate and convert one entry (see the module docstring for the rules).

    :param algo: a hyperparameter file stem, e.g. ``iddqn``
    :param env_id: gymnasium id (ranch ids get their ``env_kwargs`` checked)
    :param mapping: the entry as loaded by ``yaml.safe_load`` (plus overrides)
    :raises HyperparamError: unknown keys (all named), wrong types, values out of range
    """
    algo_cls = algorithm_class(algo)
    raw = _as_mapping(f"{algo}.yml[{env_id}]", mapping)
    ctor = _constructor_defaults(algo_cls)
    reserved = sorted(set(raw) & set(RESERVED_KEYS))
    if reserved:
        reasons = "; ".join(f"{k}: {RESERVED_KEYS[k]}" for k in reserved)
        raise HyperparamError(f"key(s) not allowed in a hyperparameter file: {reasons}")
    _reject_unknown(f"{algo}.yml[{env_id}]", raw, (set(ctor) | ZOO_KEYS) - set(RESERVED_KEYS))
    if "n_timesteps" not in raw:
        raise HyperparamError(f"{algo}.yml[{env_id}] must set n_timesteps")
    kwargs: dict[str, Any] = {"policy": raw.get("policy", "MlpPolicy")}
    _pick("policy", kwargs["policy"], algo_cls.policy_aliases)
    buffer_cls = None
    if raw.get("replay_buffer_class") is not None:
        buffer_cls = _pick("replay_buffer_class", raw["replay_buffer_class"], replay_buffer_classes())
        kwargs["replay_buffer_class"] = buffer_cls
    for key, value in raw.items():
        if key in ZOO_KEYS or key in ("policy", "replay_buffer_class"):
            continue
        if key == "train_freq":
            kwargs[key] = _train_freq(value)
        elif key == "policy_kwargs":
            kwargs[key] = _policy_kwargs(value)
        elif key == "replay_buffer_kwargs":
            kwargs[key] = _buffer_kwargs(value, buffer_cls or default_buffer_class(algo))
        elif key == "target_update_kwargs":
            kwargs[key] = _checked_options(key, value, target_update_options())
        elif key in _SCALARS:
            kwargs[key] = _SCALARS[key].check(key, value)
        else:
            kwargs[key] = _check_by_default(key, value, ctor[key])
    env_kwargs = parse_env_kwargs(raw.get("env_kwargs", {}), env_id)
    if "features_extractor" in kwargs.get("policy_kwargs", {}):
        kwargs["policy_kwargs"] = entity_extractor(algo, env_id, env_kwargs, kwargs["policy_kwargs"])
    noise_type = raw.get("noise_type")
    if noise_type is not None:
        if "action_noise" not in ctor:
            raise HyperparamError(f"noise_type: {algo} has no action noise (only the TD3 files do)")
        _pick("noise_type", noise_type, _NOISE_TYPES)
    check_action_mode(algo_cls, algo, env_id, env_kwargs)
    derived = match_shaping_gamma(env_kwargs, kwargs.get("gamma", ctor.get("gamma")))
    return HyperparamEntry(
        algo=algo,
        env_id=env_id,
        n_timesteps=_SCALARS["n_timesteps"].check("n_timesteps", raw["n_timesteps"]),
        n_envs=_SCALARS["n_envs"].check("n_envs", raw.get("n_envs", 1)),
        env_kwargs=env_kwargs,
        model_kwargs=kwargs,
        noise_type=noise_type,
        noise_std=_SCALARS["noise_std"].check("noise_std", raw.get("noise_std", 0.1)),
        raw=raw,
        derived=derived,
    )


def hparams_path(algo: str) -> Path:
    """``zoo_hparams/<algo>.yml``.

    :param algo: a hyperparameter file stem, e.g. ``iddqn``
    """
    algorithm_class(algo)  # an unknown stem fails here, naming the known ones
    return HPARAMS_DIR / f"{algo}.yml"


def read_file(path: str | os.PathLike) -> dict[str, Any]:
    """``yaml.safe_load`` of a hyperparameter file: a mapping of env id -> entry.

    :param path: the YAML file
    """
    with open(path, encoding="utf-8") as stream:
        content = yaml.safe_load(stream)
    if not isinstance(content, Mapping):
        raise HyperparamError(f"{path} must hold a mapping of env ids to hyperparameters")
    return dict(content)


def load_entry(
    algo: str, env_id: str, path: str | os.PathLike | None = None, overrides: Mapping[str, Any] | None = None
) -> HyperparamEntry:
    """Read, merge overrides into, validate and convert the entry of ``env_id``.

    :param algo: a hyperparameter file stem, e.g. ``iddqn``
    :param env_id: gymnasium id, e.g. ``"RanchHerding-v0"``
    :param path: YAML file (default ``zoo_hparams/<algo>.yml``)
    :param overrides: values replacing (or, for mappings, updating) the file's
    """
    path = hparams_path(algo) if path is None else Path(path)
    content = read_file(path)
    if env_id not in content:
        raise HyperparamError(f"env_id {env_id!r} not in {path}; ids there: {', '.join(map(str, content))}")
    return parse_entry(algo, env_id, merge_overrides(content[env_id], overrides))


def load_hparams(
    algo: str,
    env_id: str,
    path: str | os.PathLike | None = None,
    overrides: Mapping[str, Any] | None = None,
    n_actions: int = 2,
) -> dict[str, Any]:
    """Constructor kwargs of ``algorithm_class(algo)`` for ``env_id`` (``policy`` included).

    :param algo: a hyperparameter file stem, e.g. ``iddqn``
    :param env_id: gymnasium id, e.g. ``"RanchHerding-v0"``
    :param path: YAML file (default ``zoo_hparams/<algo>.yml``)
    :param overrides: values replacing (or, for mappings, updating) the file's
    :param n_actions: action dimension for TD3's ``action_noise`` (2 for the ranch envs)
    """
    return load_entry(algo, env_id, path, overrides).constructor_kwargs(n_actions)
