"""Comparison presets: the grid (rows x tasks x seeds) and its budget, from ``zoo_hparams/presets/*.yml``;
:func:`grid_specs` turns a preset into its runs.

A preset says *what* to run; the hyperparameters of each algorithm come from ``zoo_hparams/<algo>.yml``
(:mod:`sb3_ranch.experiments.hparams`), optionally overridden per row by the preset's ``hyperparameters``.

Keys of a preset file (unknown keys are rejected, naming them):

``name``, ``description``
    label and one line of text for the report.
``algorithms``
    rows of :data:`sb3_ranch.experiments.algorithms.ALGORITHMS`, e.g. ``[IDDQN, MADDQN, MADQN, ISTD3]``.
``tasks``
    subset of ``("patrol", "interception", "herding")``.
``seeds``
    a count ``n`` (seeds ``0 .. n-1``) or an explicit list.
``n_timesteps``
    training budget per run in SB3 timesteps, one for every task or ``{task: budget}`` with one entry per
    task of the preset (as the hyperparameter files give each task its own budget). Under parameter
    sharing one env step of 3 robots is 3 SB3 timesteps, so 10^4 episodes x 500 steps x 3 robots = 1.5e7.
    The rows that learn from joint transitions (VDN, QMIX, MATD3: a timestep is one game step of a copy,
    all its robots) get ``n_timesteps / n_robots`` of theirs, the same game steps (and ``eval_freq``,
    ``checkpoint_freq`` scaled alike): :func:`grid_specs`.
``eval_episodes``
    greedy episodes of the final evaluation of every run (the table's numbers).
``eval_freq``, ``curve_episodes``
    learning curve: every ``eval_freq`` timesteps, ``curve_episodes`` greedy episodes (0: no curve).
``env_kwargs``
    keyword arguments of every env (``max_cycles``, ``n_cattle``, ``n_robots``, ...).
``hyperparameters``
    ``{row or "*": {constructor kwarg: value}}`` applied on top of the YAML (``"*"`` = every learner).
``checkpoint_freq``
    save a model checkpoint every that many timesteps (0 = only the final model).
``paper_settings``
    ``true``: every row starts from the paper's settings (:mod:`sb3_ranch.experiments.paper`, by the
    row's class: :func:`~sb3_ranch.experiments.algorithms.paper_overrides`) and every env from the paper's
    literal env kwargs; the preset's own ``hyperparameters`` and ``env_kwargs`` apply on top.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from sb3_ranch._validation import is_integer
from sb3_ranch.experiments.algorithms import get_algorithm, paper_overrides
from sb3_ranch.experiments.hparams import HPARAMS_DIR
from sb3_ranch.experiments.paper import PAPER_ENV_KWARGS
from sb3_ranch.experiments.spec import RunSpec, robots_per_timestep
from sb3_ranch.tasks import TASKS

PRESET_DIR = HPARAMS_DIR / "presets"
PRESET_NAMES = ("smoke", "quick", "standard", "paper", "ablations", "variants")


def _frozen(mapping: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping or {}))


@dataclass(frozen=True)
class Preset:
    """A validated comparison grid; see the module docstring for the meaning of every field."""

    name: str
    algorithms: tuple[str, ...]
    tasks: tuple[str, ...]
    seeds: tuple[int, ...]
    n_timesteps: int | Mapping[str, int]
    eval_episodes: int
    eval_freq: int = 0
    curve_episodes: int = 3
    env_kwargs: Mapping[str, Any] = field(default_factory=lambda: _frozen({}))
    hyperparameters: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: _frozen({}))
    checkpoint_freq: int = 0
    description: str = ""
    paper_settings: bool = False

    def __post_init__(self) -> None:
        if not self.algorithms:
            raise ValueError("algorithms: at least one row is needed")
        canonical = tuple(get_algorithm(name).name for name in self.algorithms)
        object.__setattr__(self, "algorithms", canonical)
        unknown_tasks = sorted(set(self.tasks) - set(TASKS))
        if not self.tasks or unknown_tasks:
            raise ValueError(f"tasks: must be a non-empty subset of {list(TASKS)}, got {list(self.tasks)}")
        if not self.seeds or any(seed < 0 for seed in self.seeds) or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"seeds: must be distinct integers >= 0, got {list(self.seeds)}")
        self._check_budgets()
        for name, minimum in (
            ("eval_episodes", 1),
            ("eval_freq", 0),
            ("curve_episodes", 1),
        ):
            value = getattr(self, name)
            if not is_integer(value) or value < minimum:
                raise ValueError(f"{name}: must be an integer >= {minimum}, got {value!r}")
        if not is_integer(self.checkpoint_freq) or self.checkpoint_freq < 0:
            raise ValueError(f"checkpoint_freq: must be an integer >= 0, got {self.checkpoint_freq!r}")
        for row in self.hyperparameters:
            if row != "*":
                get_algorithm(row)
        if not isinstance(self.paper_settings, bool):
            raise ValueError(f"paper_settings: must be true or false, got {self.paper_settings!r}")
        if self.paper_settings:  # the paper's env under the preset's own env kwargs
            object.__setattr__(self, "env_kwargs", {**PAPER_ENV_KWARGS, **self.env_kwargs})
        object.__setattr__(self, "env_kwargs", _frozen(self.env_kwargs))
        object.__setattr__(
            self, "hyperparameters", _frozen({row: _frozen(kw) for row, kw in self.hyperparameters.items()})
        )

    def _check_budgets(self) -> None:
        if isinstance(self.n_timesteps, Mapping):
            if set(self.n_timesteps) != set(self.tasks):
                raise ValueError(
                    f"n_timesteps: a per-task budget needs one entry per task {list(self.tasks)}, "
                    f"got {sorted(self.n_timesteps)}"
                )
            object.__setattr__(self, "n_timesteps", _frozen(self.n_timesteps))
            named = {f"n_timesteps[{task}]": value for task, value in self.n_timesteps.items()}
        else:
            named = {"n_timesteps": self.n_timesteps}
        for where, value in named.items():
            if not is_integer(value) or value < 1:
                raise ValueError(f"{where}: must be an integer >= 1, got {value!r}")

    def budget(self, task: str) -> int:
        """The training budget of the task's runs in robot transitions (SB3 timesteps of a shared policy)."""
        budgets = self.n_timesteps
        if not isinstance(budgets, Mapping):
            return int(budgets)
        if task not in budgets:
            raise ValueError(f"preset {self.name!r} has no budget for {task!r}: n_timesteps {dict(budgets)}")
        return int(budgets[task])

    def overrides_for(self, algorithm: str) -> dict[str, Any]:
        """The preset's hyperparameter overrides for one row, each replacing the one before: the paper's
        settings (with ``paper_settings``), then ``"*"``, then the row's own."""
        rows = {key.lower(): value for key, value in self.hyperparameters.items()}
        paper = paper_overrides(get_algorithm(algorithm)) if self.paper_settings else {}
        return {**paper, **rows.get("*", {}), **rows.get(algorithm.lower(), {})}

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for result files and the report)."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["algorithms"], data["tasks"], data["seeds"] = (
            list(self.algorithms),
            list(self.tasks),
            list(self.seeds),
        )
        if isinstance(self.n_timesteps, Mapping):
            data["n_timesteps"] = dict(self.n_timesteps)
        data["env_kwargs"] = dict(self.env_kwargs)
        data["hyperparameters"] = {row: dict(kw) for row, kw in self.hyperparameters.items()}
        return data


def _seeds(value: Any, source: str) -> tuple[int, ...]:
    """``seeds: 5`` (seeds 0-4) or ``seeds: [3, 7]``; anything else (``"3"``, ``2.0``, ``[-1]``) fails."""

    def is_seed(s: Any) -> bool:
        return is_integer(s) and s >= 0

    if is_seed(value) and value >= 1:
        return tuple(range(value))
    if isinstance(value, list | tuple) and value and all(is_seed(s) for s in value):
        return tuple(value)
    raise ValueError(f"{source}: seeds must be a count >= 1 or a list of seeds >= 0, got {value!r}")


def preset_from_dict(data: Mapping[str, Any], source: str = "preset") -> Preset:
    """Build a :class:`Preset` from parsed YAML, rejecting unknown keys by name.

    :param data: the mapping read from a preset file.
    :param source: where it came from, for error messages.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a preset must be a YAML mapping, got {type(data).__name__}")
    allowed = {f.name for f in fields(Preset)}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ValueError(f"{source}: unknown preset keys {unknown}; allowed: {sorted(allowed)}")
    values = dict(data)
    values["seeds"] = _seeds(values.get("seeds", 1), source)
    values["algorithms"] = tuple(values.get("algorithms", ()))
    values["tasks"] = tuple(values.get("tasks", TASKS))

    def whole(value: Any) -> Any:  # YAML reads 1.5e7 as a float
        return int(value) if isinstance(value, float) and value.is_integer() else value

    for name in ("n_timesteps", "eval_freq"):
        if isinstance(values.get(name), Mapping):
            values[name] = {key: whole(value) for key, value in values[name].items()}
        elif name in values:
            values[name] = whole(values[name])
    try:
        return Preset(**values)
    except TypeError as error:  # a required key missing
        raise ValueError(f"{source}: {error}") from None


def load_preset(name_or_path: str | Path) -> Preset:
    """Load a shipped preset by name (``smoke``, ``standard``, ``paper``) or any preset YAML file by path.

    :raises ValueError: for an unknown name, a missing file, unknown keys or invalid values.
    """
    path = Path(name_or_path)
    if str(name_or_path) in PRESET_NAMES:
        path = PRESET_DIR / f"{name_or_path}.yml"
    elif path.suffix not in (".yml", ".yaml"):
        raise ValueError(
            f"preset must be one of {list(PRESET_NAMES)} or a .yml file, got {str(name_or_path)!r}"
        )
    if not path.is_file():
        raise ValueError(f"preset file not found: {path}")
    with path.open(encoding="utf-8") as stream:
        data = yaml.safe_load(stream)
    return preset_from_dict(data, source=str(path))


def _plain(mapping: Mapping[str, Any]) -> dict[str, Any]:
    """A deep plain-``dict`` copy (picklable, JSON-equal to what a result file stores)."""
    return json.loads(json.dumps(mapping, default=dict))


def grid_specs(preset: Preset) -> list[RunSpec]:
    """The preset's runs, seed by seed (an interrupted grid leaves whole seeds finished first). The
    budget is the preset's in robot transitions: a joint-transition row trains the same game steps
    (:func:`robots_per_timestep`).

    :param preset: the grid
    """
    specs = []
    for seed in preset.seeds:
        for task in preset.tasks:
            for algorithm in preset.algorithms:
                per_timestep = robots_per_timestep(algorithm, task, preset.env_kwargs)
                specs.append(
                    RunSpec(
                        algorithm=algorithm,
                        task=task,
                        seed=seed,
                        n_timesteps=max(preset.budget(task) // per_timestep, 1),
                        eval_episodes=preset.eval_episodes,
                        eval_freq=preset.eval_freq // per_timestep,
                        curve_episodes=preset.curve_episodes,
                        env_kwargs=_plain(preset.env_kwargs),
                        hyperparameters=_plain(preset.overrides_for(algorithm)),
                        checkpoint_freq=preset.checkpoint_freq // per_timestep,
                    )
                )
    return specs
