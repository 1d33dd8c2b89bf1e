"""Where each value of a run comes from: the layers of its hyperparameters, as ``sb3-ranch train ...
--print-config`` prints them.

A learner's values are layered, each layer over the ones before it (nested mappings such as
``replay_buffer_kwargs`` and ``env_kwargs`` key by key,
:func:`~sb3_ranch.experiments.hparams.merge_overrides`; the order of
:func:`~sb3_ranch.experiments.spec.resolve_run`):

1. class default: the algorithm's constructor, its buffer's options, IDDQN's target update options;
2. file: the task's entry of ``zoo_hparams/<hparams_key>.yml`` (or the run's ``hparams_path``);
3. row: the row's ``overrides`` in the algorithm registry (:mod:`sb3_ranch.experiments.algorithms`);
4. the run's ``hyperparameters`` (a preset's: the paper's settings with ``paper_settings``, ``"*"``, the
   row's own), then the run's ``env_kwargs`` (a preset's, then ``--env-kwarg``).

Env kwargs no layer sets are the env constructor's defaults. One value is derived rather than set: a
shaped reward's ``env_kwargs.shaping_gamma`` is filled in from ``gamma`` when no layer gives it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_ranch.buffers import TSValueReplayBuffer
from sb3_ranch.envs.core.base import SHAPED_MODES
from sb3_ranch.experiments._hparam_checks import _constructor_defaults
from sb3_ranch.experiments.algorithms import get_algorithm
from sb3_ranch.experiments.env_entry import env_options
from sb3_ranch.experiments.hparams import (
    RESERVED_KEYS,
    HyperparamEntry,
    algorithm_class,
    buffer_options,
    default_buffer_class,
    hparams_path,
    read_file,
    replay_buffer_classes,
    target_update_options,
)
from sb3_ranch.experiments.spec import ResolvedRun, RunSpec
from sb3_ranch.tasks import env_id_of

#: a named layer of values (nested mappings one level deep, as the merge treats them)
Layer = tuple[str, Mapping[str, Any]]
#: keys whose children are options of their own (listed one by one)
_NESTED = ("replay_buffer_kwargs", "target_update_kwargs", "policy_kwargs", "env_kwargs")


@dataclass(frozen=True)
class Setting:
    """One resolved value and the layer it comes from.

    :param key: dotted name (``gamma``, ``replay_buffer_kwargs.admission_ratio``, ``env_kwargs.n_robots``)
    :param value: the value the run uses
    :param source: the layer that set it (``class default (IDDQN)``, ``file zoo_hparams/iddqn.yml``, ...)
    """

    key: str
    value: Any
    source: str


def spec_layers(spec: RunSpec) -> list[Layer]:
    """The run's own layers, for a spec whose origin (preset, flags) is not known."""
    return [
        ("run hyperparameters", spec.hyperparameters),
        ("run env_kwargs", {"env_kwargs": spec.env_kwargs}),
    ]


def default_layers(algo: str, replay_buffer_class: str | None = None) -> list[Layer]:
    """The class defaults under a file's entry, by dotted key: the constructor's arguments a file may set,
    the buffer's options (``replay_buffer_kwargs.<name>``) and IDDQN's ``target_update_kwargs.<name>``.

    :param algo: a hyperparameter file stem, e.g. ``iddqn``
    :param replay_buffer_class: the entry's buffer name (``None``: the algorithm's default buffer)
    """
    algo_cls = algorithm_class(algo)
    constructor = _constructor_defaults(algo_cls)
    skipped = {*RESERVED_KEYS, *_NESTED, "env", "policy"}
    own = {key: value for key, value in constructor.items() if key not in skipped}
    buffer_cls = replay_buffer_classes().get(replay_buffer_class or "") or default_buffer_class(algo)
    layers: list[Layer] = [
        (f"class default ({algo_cls.__name__})", own),
        (f"class default ({buffer_cls.__name__})", {"replay_buffer_kwargs": buffer_options(buffer_cls)}),
    ]
    # IDDQN merges its own mechanism defaults over the TS buffer's (IDDQN.mechanism_defaults)
    mechanism_defaults = getattr(algo_cls, "mechanism_defaults", None)
    if mechanism_defaults and issubclass(buffer_cls, TSValueReplayBuffer):
        label = f"class default ({algo_cls.__name__}.mechanism_defaults)"
        layers.append((label, {"replay_buffer_kwargs": dict(mechanism_defaults)}))
    if "target_update_kwargs" in constructor:
        target = {"target_update_kwargs": target_update_options()}
        layers.append(("class default (AdaptiveTargetUpdateConfig)", target))
    return layers


def _flatten(mapping: Mapping[str, Any]) -> dict[str, Any]:
    """One level of nesting as dotted keys (``{"a": {"b": 1}}`` -> ``{"a.b": 1}``)."""
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        if key in _NESTED and isinstance(value, Mapping):
            flat.update({f"{key}.{sub}": item for sub, item in value.items()})
        else:
            flat[key] = value
    return flat


def _sources(layers: Sequence[Layer]) -> dict[str, str]:
    """Dotted key -> label of the last layer that set it (a plain value replaces a whole mapping)."""
    source: dict[str, str] = {}
    for label, layer in layers:
        for key, value in layer.items():
            if key in _NESTED and isinstance(value, Mapping):
                source.update({f"{key}.{sub}": label for sub in value})
                continue
            for stale in [k for k in source if k.startswith(f"{key}.")]:
                del source[stale]
            source[key] = label
    return source


def run_settings(run: ResolvedRun, layers: Sequence[Layer] | None = None) -> list[Setting]:
    """Every value of a resolved run with the layer it comes from (see the module docstring).

    :param run: the run, as :func:`~sb3_ranch.experiments.spec.resolve_run` resolved it
    :param layers: the run's own layers, lowest first, as its caller built its spec (default:
        :func:`spec_layers`); they must merge to the spec's ``hyperparameters`` and ``env_kwargs``
    """
    spec, row = run.spec, get_algorithm(run.spec.algorithm)
    env_defaults = {f"env_kwargs.{k}": v for k, v in env_options(spec.task).items()}
    upper = list(spec_layers(spec) if layers is None else layers)
    if run.entry is None or row.hparams_key is None:  # the heuristic: env kwargs only
        final = {**env_defaults, **{f"env_kwargs.{k}": v for k, v in run.env_kwargs.items()}}
        source = _sources([("env default", {"env_kwargs": env_options(spec.task)}), *upper])
        return [Setting(key, value, source[key]) for key, value in final.items()]
    entry = run.entry
    path = Path(spec.hparams_path) if spec.hparams_path else hparams_path(row.hparams_key)
    label = f"zoo_hparams/{path.name}" if path == hparams_path(row.hparams_key) else str(path)
    defaults = default_layers(row.hparams_key, entry.raw.get("replay_buffer_class"))
    stack = [
        *defaults,
        (f"file {label}", read_file(path)[env_id_of(spec.task)]),
        (f"row {row.name}", row.overrides),
        *upper,
    ]
    source = {**{key: "env default" for key in env_defaults}, **_sources(stack)}
    _credit_shaping_gamma(entry, source)
    raw = {k: v for k, v in entry.raw.items() if k not in ("n_timesteps", "env_kwargs")}  # budget: the spec's
    final: dict[str, Any] = {}
    for _, layer in defaults:
        final.update(_flatten(layer))
    final.update({**_flatten(raw), **env_defaults, **_flatten({"env_kwargs": entry.env_kwargs})})
    return [Setting(key, value, source[key]) for key, value in final.items()]


def _credit_shaping_gamma(entry: HyperparamEntry, source: dict[str, str]) -> None:
    """Mark the values the loader derived, and say whether a given shaping gamma is checked or unused."""
    for key, followed in entry.derived.items():
        source[key] = f"derived: = {followed}"
    if "shaping_gamma" in entry.env_kwargs and "env_kwargs.shaping_gamma" not in entry.derived:
        shaped = entry.env_kwargs.get("reward_mode") in SHAPED_MODES
        source["env_kwargs.shaping_gamma"] += (
            " (checked: = gamma or 1)" if shaped else " (unused: not shaped)"
        )


def _text(value: Any) -> str:
    try:
        return json.dumps(value)
    except TypeError:
        return repr(value)


def format_settings(run: ResolvedRun, settings: Sequence[Setting]) -> str:
    """The table ``--print-config`` prints: a header with the run, then ``key  value  source`` lines.

    :param run: the run
    :param settings: its values, from :func:`run_settings`
    """
    spec = run.spec
    model = "the scripted heuristic" if run.model_class is None else run.model_class.__qualname__
    lines = [
        f"{spec.algorithm} on {spec.task} ({env_id_of(spec.task)}), seed {spec.seed}: {model}, "
        f"{spec.n_timesteps:,} timesteps, {spec.eval_episodes} evaluation episodes",
        "layers, each over the ones before: class default < file < row < preset / run < --env-kwarg "
        "(docs/experiments.md, 'Hyperparameters: where each value comes from')",
        "",
    ]
    width = max(len(s.key) for s in settings) + 2
    value_width = min(max(len(_text(s.value)) for s in settings), 24) + 2
    lines += [f"{s.key:<{width}}{_text(s.value):<{value_width}}{s.source}" for s in settings]
    return "\n".join(lines)
