"""The standard suite: DQN, DDQN, PER-DDQN, IDDQN and its variants with rl_zoo3's tuned DQN values.

Each run trains one row (``studies/standard_suite.yml``) on one task with the installed rl_zoo3 package's
``hyperparams/dqn.yml`` entry for that task (plus the row's overrides), evaluates it greedily on held-out
env seeds during training (learning curve, timesteps to the task's threshold) and after it (final
return), and writes one JSON file per run under ``OUT/SEED_SET/TASK/ROW/seed_N.json``. Finished runs are
skipped (resume); a run whose stored settings or class defaults (IDDQN's mechanism defaults, which a
row's hyperparameters may leave out) differ from the current ones is an error. At the end the
table is printed: per task and row, the IQM of the final returns with a 95 % stratified bootstrap
interval, the solve rate (share of seeds whose final return reaches the threshold), the median timesteps
to threshold and the two-sided rank-sum p against the reference row; ``summary.csv`` holds one line per run.

    python studies/standard_suite.py --seed-set tuning --out results/suite
    python studies/standard_suite.py --seed-set report --rows DDQN IDDQN --tasks CartPole-v1 --jobs 1
    python studies/standard_suite.py --seed-set report --out results/suite --table-only
    python studies/standard_suite.py --seed-set report --out results/suite --table-only \
        --record results_record/suite_report.json       # commit the runs' summaries behind the docs table
    python studies/standard_suite.py --from-record results_record/suite_report.json   # rebuild that table
"""

from __future__ import annotations

import argparse
import ast
import csv
import inspect
import json
import math
import os
import subprocess
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
import yaml
from _replay_probe import ProbedTSBuffer, replay_figures
from _suite_tables import (
    read_record,
    summary_rows,
    tables_text,
    write_figure,
    write_record,
)
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.experiments.hparams import replay_buffer_classes

STUDY_FILE = Path(__file__).with_suffix(".yml")
ALGORITHM_CLASSES = {"DQN": DQN, "DDQN": DDQN, "IDDQN": IDDQN}
#: held-out env seeds: final evaluation and learning-curve episodes never reuse a training seed
EVAL_SEED_BASE, CURVE_SEED_BASE = 1_000_000, 2_000_000
#: rl_zoo3 keys that are not constructor arguments
_ZOO_META = ("n_timesteps", "policy")
#: hyperparameters every DQN-family row shares (the mechanisms' options are the rows' own)
_GENERAL = (
    "learning_rate", "buffer_size", "learning_starts", "batch_size", "tau", "gamma", "train_freq",
    "gradient_steps", "target_update_interval", "exploration_fraction", "exploration_initial_eps",
    "exploration_final_eps", "max_grad_norm",
)  # fmt: skip


@dataclass(frozen=True)
class RunSpec:
    """Everything that decides one run's result (stored with it; resume compares it)."""

    task: str
    row: str
    seed: int
    seed_set: str
    algo: str
    n_timesteps: int
    hyperparams: dict[str, Any]
    threshold: float
    eval_freq: int
    eval_episodes: int
    curve_episodes: int

    @property
    def path(self) -> Path:
        return Path(self.seed_set) / self.task / self.row / f"seed_{self.seed}.json"


@dataclass
class Study:
    """The study file, read once."""

    tasks: dict[str, dict[str, float]]
    default_tasks: list[str]
    seed_sets: dict[str, list[int]]
    eval_episodes: int
    curve_episodes: int
    reference_row: str
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def read(cls, path: Path = STUDY_FILE) -> Study:
        with open(path) as stream:
            return cls(**yaml.safe_load(stream))


def zoo_dqn_entry(env_id: str) -> dict[str, Any]:
    """rl_zoo3's ``hyperparams/dqn.yml`` entry for ``env_id``, from the installed package, with its
    ``policy_kwargs`` string (``"dict(net_arch=[256, 256])"``) parsed as literals (never evaluated)."""
    import rl_zoo3  # lazy: an optional extra, only this study needs it

    with open(Path(rl_zoo3.__file__).parent / "hyperparams" / "dqn.yml") as stream:
        entries = yaml.safe_load(stream)
    if env_id not in entries:
        raise ValueError(f"env_id: rl_zoo3's dqn.yml has no entry for {env_id!r}")
    entry = dict(entries[env_id])
    if isinstance(entry.get("policy_kwargs"), str):
        entry["policy_kwargs"] = _literal_dict_call(entry["policy_kwargs"])
    unsupported = sorted(set(entry) - {*_ZOO_META, *_constructor_keys()})
    if unsupported:
        raise ValueError(f"rl_zoo3's {env_id} entry uses keys this suite does not handle: {unsupported}")
    return entry


def _constructor_keys() -> set[str]:
    return set(inspect.signature(DQN.__init__).parameters)


def _literal_dict_call(text: str) -> dict[str, Any]:
    """``"dict(a=[1, 2], b=0.5)"`` -> ``{"a": [1, 2], "b": 0.5}``, literals only."""
    call = ast.parse(text, mode="eval").body
    if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and call.func.id == "dict"):
        raise ValueError(f"policy_kwargs must be a dict(...) of literals, got {text!r}")
    if call.args:
        raise ValueError(f"policy_kwargs must use keyword arguments only, got {text!r}")
    return {keyword.arg: ast.literal_eval(keyword.value) for keyword in call.keywords}


def dqn_general_defaults(entry: Mapping[str, Any]) -> dict[str, Any]:
    """SB3 DQN's defaults for the general hyperparameters ``entry`` leaves out where IDDQN's class default
    differs (tau: DQN 1, IDDQN the paper's 0.01), so every row runs with what DQN runs with and only
    the mechanisms differ. The drop-in row ``IDDQN-class-tau`` keeps IDDQN's own default instead."""
    dqn = inspect.signature(DQN.__init__).parameters
    iddqn = inspect.signature(IDDQN.__init__).parameters
    return {
        name: dqn[name].default
        for name in _GENERAL
        if name not in entry and dqn[name].default != iddqn[name].default
    }


def merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides`` merged in, mappings key by key (as the experiment grid merges rows)."""
    merged = dict(base)
    for key, value in overrides.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def make_spec(
    study: Study, task: str, row: str, seed: int, seed_set: str, n_timesteps: int | None = None
) -> RunSpec:
    """Resolve one run: the zoo entry, the row's overrides, the task's evaluation settings."""
    if row not in study.rows:
        raise ValueError(f"row must be one of {sorted(study.rows)}, got {row!r}")
    if task not in study.tasks:
        raise ValueError(f"task must be one of {sorted(study.tasks)}, got {task!r}")
    overrides = dict(study.rows[row])
    algo = overrides.pop("algo")
    entry = zoo_dqn_entry(task)
    budget = int(entry.pop("n_timesteps") if n_timesteps is None else n_timesteps)
    entry.pop("n_timesteps", None)
    task_cfg = study.tasks[task]
    return RunSpec(
        task=task,
        row=row,
        seed=seed,
        seed_set=seed_set,
        algo=algo,
        n_timesteps=budget,
        hyperparams=merge({**entry, **dqn_general_defaults(entry)}, overrides),
        threshold=float(task_cfg["threshold"]),
        eval_freq=int(task_cfg["eval_freq"]),
        eval_episodes=study.eval_episodes,
        curve_episodes=study.curve_episodes,
    )


def class_defaults(spec: RunSpec) -> dict[str, Any]:
    """The class defaults ``spec``'s run depends on: IDDQN's mechanism defaults
    (``IDDQN.mechanism_defaults``) that its ``replay_buffer_kwargs`` leave out. Stored with each run, so a
    resume notices when they change."""
    defaults = getattr(ALGORITHM_CLASSES[spec.algo], "mechanism_defaults", {})
    written_out = spec.hyperparams.get("replay_buffer_kwargs") or {}
    return {key: value for key, value in defaults.items() if key not in written_out}


def greedy_returns(model: Any, env_id: str, seeds: Sequence[int]) -> list[float]:
    """Undiscounted return of one greedy episode per env seed (``predict(deterministic=True)``)."""
    env = gym.make(env_id)
    returns = []
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(int(action))
            total, done = total + float(reward), terminated or truncated
        returns.append(total)
    env.close()
    return returns


class CurveCallback(BaseCallback):
    """Greedy returns every ``spec.eval_freq`` timesteps on held-out seeds (the learning curve)."""

    def __init__(self, spec: RunSpec) -> None:
        super().__init__()
        self.spec = spec
        self.curve: list[tuple[int, float]] = []

    def _on_step(self) -> bool:
        if self.num_timesteps % self.spec.eval_freq == 0:
            point = len(self.curve)
            base = CURVE_SEED_BASE + 1000 * self.spec.seed + self.spec.curve_episodes * point
            seeds = range(base, base + self.spec.curve_episodes)
            self.curve.append(
                (self.num_timesteps, float(np.mean(greedy_returns(self.model, self.spec.task, seeds))))
            )
        return True


def build_model(spec: RunSpec, replay_buffer_class: type | None = None) -> Any:
    """The row's model with the resolved hyperparameters (buffer class names from the whitelist).

    :param spec: the run.
    :param replay_buffer_class: a buffer class to use instead (e.g. a probing subclass of the row's).
    """
    kwargs = dict(spec.hyperparams)
    policy = kwargs.pop("policy", "MlpPolicy")
    if "replay_buffer_class" in kwargs:
        kwargs["replay_buffer_class"] = replay_buffer_classes()[kwargs["replay_buffer_class"]]
    if replay_buffer_class is not None:
        kwargs["replay_buffer_class"] = replay_buffer_class
    return ALGORITHM_CLASSES[spec.algo](policy, spec.task, seed=spec.seed, **kwargs)


def commit() -> str:
    """The code commit (``git describe --always --dirty``) of this checkout."""
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run(
        ["git", "describe", "--always", "--dirty"], cwd=root, capture_output=True, text=True
    )
    return done.stdout.strip() or "unknown"


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Train, evaluate and summarise one run (one process, one thread)."""
    th.set_num_threads(1)
    started = time.process_time()
    probed = spec.algo == "IDDQN" and spec.hyperparams.get("replay_buffer_class", "TSValueReplayBuffer") == (
        "TSValueReplayBuffer"
    )  # the probe only reads: the run is the same
    model = build_model(spec, ProbedTSBuffer if probed else None)
    callback = CurveCallback(spec)
    model.learn(spec.n_timesteps, callback=callback)
    base = EVAL_SEED_BASE + 1000 * spec.seed
    returns = greedy_returns(model, spec.task, range(base, base + spec.eval_episodes))
    reached = [t for t, value in callback.curve if value >= spec.threshold]
    return {
        "spec": asdict(spec),
        "class_defaults": class_defaults(spec),
        "final_return": float(np.mean(returns)),
        "eval_returns": returns,
        "solved": bool(np.mean(returns) >= spec.threshold),
        "timesteps_to_threshold": float(reached[0]) if reached else math.inf,
        "curve": callback.curve,
        "replay": replay_figures(model.replay_buffer),
        "tau_final": float(model.tau),
        "cpu_s": round(time.process_time() - started, 1),
        "commit": commit(),
    }


def run_and_store(spec: RunSpec, out: str) -> dict[str, Any]:
    """Run ``spec`` unless ``out`` already holds it (then load it); write atomically."""
    path = Path(out) / spec.path
    if path.exists():
        result = json.loads(path.read_text())
        if result["spec"] != json.loads(json.dumps(asdict(spec))):
            raise SystemExit(f"{path} holds a run with other settings; use another --out or delete it")
        _check_class_defaults(result, spec, path)
        return result
    result = run_one(spec)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=1))
    os.replace(tmp, path)
    print(f"{spec.task} {spec.row} seed {spec.seed}: {result['final_return']:.1f} ({result['cpu_s']} CPU-s)",
          flush=True)  # fmt: skip
    return result


def _check_class_defaults(result: Mapping[str, Any], spec: RunSpec, path: Path) -> None:
    today = class_defaults(spec)
    stored = result.get("class_defaults")
    if stored is None and today:
        print(f"{path}: stored without class defaults (before they were recorded), taken as is", flush=True)
    elif stored is not None and stored != today:
        raise SystemExit(
            f"{path} ran with class defaults {stored}, today's are {today}; use another --out or delete it"
        )


def main() -> None:
    study = Study.read()
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--seed-set", choices=sorted(study.seed_sets), help="required unless --from-record")
    parser.add_argument("--seeds", type=int, nargs="+", help="a subset of the seed set (default: all)")
    parser.add_argument("--rows", nargs="+", default=list(study.rows), choices=sorted(study.rows))
    parser.add_argument("--tasks", nargs="+", default=study.default_tasks, choices=sorted(study.tasks))
    parser.add_argument("--out", default="results/suite", help="output folder (git-ignored results/)")
    parser.add_argument("--jobs", type=int, default=1, help="parallel training processes")
    parser.add_argument("--timesteps", type=int, help="override the zoo budget (smoke runs)")
    parser.add_argument("--table-only", action="store_true", help="print the table of finished runs only")
    parser.add_argument("--record", type=Path, help="also write the runs' results to this JSON file")
    parser.add_argument("--from-record", type=Path, help="print the table of a record file; train nothing")
    parser.add_argument("--figure", type=Path, help="also draw the learning curves of the runs to this PNG")
    args = parser.parse_args()
    if args.from_record is not None:
        recorded = read_record(args.from_record)
        print(tables_text(recorded, study.reference_row))
        write_figure(recorded, args.figure)
        return
    if args.seed_set is None:
        parser.error("--seed-set is required (unless --from-record)")
    allowed = study.seed_sets[args.seed_set]
    seeds = args.seeds or allowed
    if not set(seeds) <= set(allowed):
        parser.error(f"--seeds must come from the {args.seed_set} set {allowed}")
    specs = [
        make_spec(study, task, row, seed, args.seed_set, args.timesteps)
        for task in args.tasks
        for row in args.rows
        for seed in seeds
    ]
    if args.table_only:
        results = [
            json.loads((Path(args.out) / s.path).read_text())
            for s in specs
            if (Path(args.out) / s.path).exists()
        ]
    elif args.jobs == 1:
        results = [run_and_store(spec, args.out) for spec in specs]
    else:
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(run_and_store, specs, [args.out] * len(specs)))
    lines = summary_rows(results)
    if lines:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        with open(Path(args.out) / f"summary_{args.seed_set}.csv", "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=list(lines[0]))
            writer.writeheader()
            writer.writerows(lines)
    if args.record is not None:
        write_record(results, args.record)
    print(tables_text(results, study.reference_row))
    write_figure(results, args.figure)


if __name__ == "__main__":
    main()
