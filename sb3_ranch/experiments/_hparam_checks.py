"""Validation primitives of the hyperparameter loader (:mod:`sb3_ranch.experiments.hparams`).

Type and range rules, unknown-key rejection, and the whitelists that turn YAML names into Python objects
(no string is ever evaluated or imported).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import torch
from torch import nn

from sb3_ranch._validation import is_bool, is_integer, is_number
from sb3_ranch.algos.entity_features import EntityPolarExtractor, HerdCentredPolarExtractor


class HyperparamError(ValueError):
    """A hyperparameter file or override is invalid (unknown key, wrong type, out of range)."""


@dataclass(frozen=True)
class _Range:
    """Type and closed/open bounds of one scalar hyperparameter (``nullable``: ``None`` is allowed too)."""

    kind: type
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    nullable: bool = False

    def describe(self) -> str:
        left = "(" if self.low_open else "["
        low = "-inf" if self.low is None else f"{self.low:g}"
        high = "inf" if self.high is None else f"{self.high:g}"
        return f"{self.kind.__name__} in {left}{low}, {high}]"

    def check(self, name: str, value: Any) -> Any:
        if value is None and self.nullable:
            return None
        _check_type(name, value, self.kind)
        if not math.isfinite(value):  # NaN passes every comparison; a number is finite (_validation)
            raise HyperparamError(f"{name} must be {self.describe()}, got {float(value)}")
        too_low = self.low is not None and (value <= self.low if self.low_open else value < self.low)
        if too_low or (self.high is not None and value > self.high):
            raise HyperparamError(f"{name} must be {self.describe()}, got {value!r}")
        return self.kind(value)  # numpy scalars -> plain Python values (YAML and JSON data)


_UNIT = _Range(float, 0.0, 1.0)
_SCALARS: dict[str, _Range] = {
    "n_timesteps": _Range(int, 1),
    "n_envs": _Range(int, 1),
    "learning_rate": _Range(float, 0.0, low_open=True),
    "buffer_size": _Range(int, 1),
    "learning_starts": _Range(int, 0),
    "batch_size": _Range(int, 1),
    "tau": _Range(float, 0.0, 1.0, low_open=True),
    "gamma": _UNIT,
    "gradient_steps": _Range(int, -1),
    "target_update_interval": _Range(int, 1),
    "exploration_fraction": _UNIT,
    "exploration_initial_eps": _UNIT,
    "exploration_final_eps": _UNIT,
    "max_grad_norm": _Range(float, 0.0, low_open=True),
    "n_steps": _Range(int, 1),
    "stats_window_size": _Range(int, 1),
    "policy_delay": _Range(int, 1),
    "target_policy_noise": _Range(float, 0.0),
    "target_noise_clip": _Range(float, 0.0),
    "noise_std": _Range(float, 0.0),
    "optimize_memory_usage": _Range(bool),
    # IDDQN's adaptive target update; None: the env's own complexity
    "env_complexity": _Range(float, 0.0, 1.0, nullable=True),
}
_NOISE_TYPES = {"normal": "normal", "ornstein-uhlenbeck": "ornstein-uhlenbeck"}
_TRAIN_FREQ_UNITS = {"step": "step", "episode": "episode"}


#: the kinds of value a hyperparameter can have, by the package's one rule (:mod:`sb3_ranch._validation`):
#: ints count as floats, bools never count as numbers, numpy scalars count like Python's
_KINDS: dict[type, Callable[[Any], bool]] = {bool: is_bool, int: is_integer, float: is_number}


def _check_type(name: str, value: Any, kind: type) -> None:
    """Raise unless ``value`` is a ``kind`` (:data:`_KINDS`; ``str`` by ``isinstance``)."""
    ok = _KINDS[kind](value) if kind in _KINDS else isinstance(value, kind)
    if not ok:
        hint = ""
        if isinstance(value, str) and kind in (int, float):
            hint = " (YAML 1.1 reads 1e5 as a string: write 100000 or 1.0e5)"
        raise HyperparamError(f"{name} must be {kind.__name__}, got {type(value).__name__} {value!r}{hint}")


def _reject_unknown(where: str, keys: Any, allowed: Any) -> None:
    unknown = sorted(set(keys) - set(allowed))
    if unknown:
        raise HyperparamError(
            f"unknown key(s) in {where}: {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )


def _as_mapping(name: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise HyperparamError(f"{name} must be a mapping, got {type(value).__name__} {value!r}")
    return dict(value)


# ----- whitelists: names in YAML -> Python objects ------------------------------------------------------
def _activation(name: str) -> type:
    table = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU, "silu": nn.SiLU}
    return _pick("policy_kwargs.activation_fn", name, table)


def _optimizer(name: str) -> type:
    table = {"adam": torch.optim.Adam, "adamw": torch.optim.AdamW, "rmsprop": torch.optim.RMSprop}
    return _pick("policy_kwargs.optimizer_class", name, table)


def _features_extractor(name: str | None) -> type | None:
    # resolved into SB3's features_extractor_class / _kwargs by the loader, which knows the env's layout;
    # null keeps SB3's flat input (a preset or trial undoing a file's extractor)
    if name is None:
        return None
    extractors = {"entity_polar": EntityPolarExtractor, "entity_polar_herd": HerdCentredPolarExtractor}
    return _pick("policy_kwargs.features_extractor", name, extractors)


def _pick(name: str, value: Any, table: Mapping[str, Any]) -> Any:
    if not isinstance(value, str) or value not in table:
        raise HyperparamError(f"{name} must be one of {', '.join(table)}, got {value!r}")
    return table[value]


def _constructor_defaults(cls: type) -> dict[str, Any]:
    """Keyword arguments of ``cls.__init__`` with their defaults (``inspect.Parameter.empty`` if none)."""
    params = inspect.signature(cls.__init__).parameters.items()
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return {name: p.default for name, p in params if name != "self" and p.kind in kinds}


# ----- validation of one entry ----------------------------------------------------------------------------
def _check_by_default(name: str, value: Any, default: Any) -> Any:
    """Validate a key without an explicit rule by the type of its default value."""
    if isinstance(default, (bool, int, float, str)):
        _check_type(name, value, type(default))
        return float(value) if isinstance(default, float) else value
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise HyperparamError(f"{name} must be a scalar (bool, int, float, str or null), got {value!r}")


def _train_freq(value: Any) -> int | tuple[int, str]:
    if isinstance(value, list) and len(value) == 2:
        freq, unit = value
        return (_Range(int, 1).check("train_freq[0]", freq), _pick("train_freq[1]", unit, _TRAIN_FREQ_UNITS))
    return _Range(int, 1).check("train_freq", value)


def _net_arch(value: Any) -> list[int] | dict[str, list[int]]:
    if isinstance(value, Mapping):
        _reject_unknown("policy_kwargs.net_arch", value, ("pi", "qf"))
        return {key: _net_arch(layers) for key, layers in value.items()}  # type: ignore[misc]
    if not isinstance(value, list) or not value:
        raise HyperparamError(f"policy_kwargs.net_arch must be a non-empty list of sizes, got {value!r}")
    return [_Range(int, 1).check("policy_kwargs.net_arch[i]", size) for size in value]


_POLICY_KWARGS: dict[str, Callable[[Any], Any]] = {
    "net_arch": _net_arch,
    "activation_fn": _activation,
    "optimizer_class": _optimizer,
    "features_extractor": _features_extractor,
    "n_critics": lambda v: _Range(int, 1).check("policy_kwargs.n_critics", v),
    "share_features_extractor": lambda v: _Range(bool).check("policy_kwargs.share_features_extractor", v),
    "normalize_images": lambda v: _Range(bool).check("policy_kwargs.normalize_images", v),
    "optimizer_kwargs": lambda v: {
        k: _check_by_default(f"policy_kwargs.optimizer_kwargs.{k}", x, None)
        for k, x in _as_mapping("policy_kwargs.optimizer_kwargs", v).items()
    },
}


def _policy_kwargs(value: Any) -> dict[str, Any]:
    mapping = _as_mapping("policy_kwargs", value)
    _reject_unknown("policy_kwargs", mapping, _POLICY_KWARGS)
    return {key: _POLICY_KWARGS[key](item) for key, item in mapping.items()}


def _dataclass_defaults(cls: type) -> dict[str, Any]:
    return {f.name: f.default for f in dataclasses.fields(cls)}


def _checked_options(name: str, value: Any, defaults: Mapping[str, Any]) -> dict[str, Any]:
    """A mapping of keyword options: keys must be in ``defaults``, types follow the defaults."""
    mapping = _as_mapping(name, value)
    _reject_unknown(name, mapping, defaults)
    return {k: _check_by_default(f"{name}.{k}", v, defaults[k]) for k, v in mapping.items()}
