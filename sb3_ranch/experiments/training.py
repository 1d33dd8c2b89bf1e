"""One run of the comparison: build the env and model from the hyperparameter files, train, evaluate.

:func:`execute_run` is what a grid worker (``runner``) and ``sb3-ranch train`` call. It trains with SB3's
``learn`` plus the callbacks of :mod:`sb3_ranch.experiments.callbacks` (task metrics in TensorBoard,
learning curve, checkpoints; on Ctrl-C the model is saved to ``interrupted.zip`` before the interrupt
propagates), saves ``model.zip``, then runs the greedy evaluation episodes on a ``ParallelEnv`` of the same
task and action mode and returns the result record (a JSON-ready dict):

``run_id``, ``spec``, ``summary`` (:func:`sb3_ranch.experiments.evaluation.summarize`), ``episodes`` (per
episode metrics), ``trajectories`` (robot positions of the first ``n_trajectories`` episodes),
``herds`` (their herd at the start and the end), ``curve`` (learning-curve points), ``hyperparameters``
(the validated file entry), ``env_kwargs``, ``timing`` (train / eval wall seconds, the run's CPU seconds,
timesteps per second) and ``versions``.
"""

from __future__ import annotations

import json
import os
import platform
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from sb3_ranch.experiments.algorithms import get_algorithm

#: evaluation episodes of seed ``s`` use env seeds ``EVAL_SEED_OFFSET + 1000 s + i``: never a training seed,
#: and the same episodes for every row, so rows are compared on identical starts.
EVAL_SEED_OFFSET = 1_000_000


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
    def eval_seed(self) -> int:
        """Seed of the first evaluation episode."""
        return EVAL_SEED_OFFSET + 1000 * self.seed

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data (mappings as dicts)."""
        return json.loads(json.dumps(asdict(self)))  # tuples -> lists, as they come back from a result file


@dataclass(frozen=True)
class TrainOptions:
    """How a learner's run is trained, apart from what it is (:class:`RunSpec`): output and hardware.

    :param progress_bar: SB3's training progress bar.
    :param verbose: SB3 verbosity.
    :param tensorboard_log: TensorBoard folder (``None``: ``OUT/tensorboard``).
    :param device: torch device of the model (SB3's ``"auto"``: CUDA if there is one, else CPU).
    """

    progress_bar: bool = False
    verbose: int = 0
    tensorboard_log: Path | None = None
    device: str = "auto"


def use_one_torch_thread() -> None:
    """One torch thread in this process: the 32x32 networks gain nothing from more, and parallel runs on a
    small CPU lose a lot to threads competing for its cores (measured: 5x the CPU time per timestep)."""
    import torch

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    torch.set_num_threads(1)


def env_id_of(task: str) -> str:
    """The gymnasium id (key of the hyperparameter files) of a task."""
    from sb3_ranch.registration import ENV_IDS

    for env_id, env_task in ENV_IDS.items():
        if env_task == task:
            return env_id
    raise ValueError(f"task must be one of {sorted(ENV_IDS.values())}, got {task!r}")


def hyperparameter_entry(spec: RunSpec) -> Any:
    """The validated hyperparameters of a learner's run: file <- row overrides <- preset <- env_kwargs."""
    from sb3_ranch.experiments.hparams import load_entry, merge_overrides

    row = get_algorithm(spec.algorithm)
    overrides = merge_overrides(dict(row.overrides), dict(spec.hyperparameters))
    if spec.env_kwargs:
        overrides = merge_overrides(overrides, {"env_kwargs": dict(spec.env_kwargs)})
    return load_entry(row.hparams_key, env_id_of(spec.task), path=spec.hparams_path, overrides=overrides)


def _env_kwargs_of(spec: RunSpec, entry: Any | None) -> dict[str, Any]:
    """The env's kwargs: the hyperparameter file's with the spec's on top (learners), or the spec's alone
    on top of the env defaults (heuristic; checked like a file's ``env_kwargs``)."""
    from sb3_ranch.experiments.hparams import check_env_kwargs

    return dict(entry.env_kwargs) if entry is not None else check_env_kwargs(spec.task, spec.env_kwargs)


def _entry_of(spec: RunSpec) -> Any | None:
    """The run's validated hyperparameters (``None`` for the heuristic, which has none)."""
    return None if get_algorithm(spec.algorithm).is_heuristic else hyperparameter_entry(spec)


def _inputs_record(spec: RunSpec, entry: Any | None) -> dict[str, Any]:
    """The resolved hyperparameters and env kwargs, exactly as ``result.json`` stores them."""
    record = {
        "hyperparameters": None if entry is None else entry.raw,
        "env_kwargs": _env_kwargs_of(spec, entry),
    }
    return json.loads(json.dumps(record))  # as read back from a result file (tuples -> lists)


def run_inputs(spec: RunSpec) -> dict[str, Any]:
    """What a run is made from besides its spec: the resolved hyperparameters (``None`` for the heuristic)
    and env kwargs, as its ``result.json`` stores them. Raises for invalid overrides or env kwargs, so a
    grid can check every run before it starts one, and a finished run whose YAML file changed since is
    seen as stale."""
    return _inputs_record(spec, _entry_of(spec))


def build_model(
    spec: RunSpec, entry: Any, tensorboard_log: Path | None = None, verbose: int = 0, device: str = "auto"
) -> Any:
    """The SB3 model of a learner's run on its parameter-sharing vector env (seeded with ``spec.seed``)."""
    from sb3_ranch.envs import make_vec_env

    env_kwargs = _env_kwargs_of(spec, entry)
    continuous = bool(env_kwargs.pop("continuous_actions", False))
    vec_env = make_vec_env(
        spec.task, n_envs=entry.n_envs, seed=spec.seed, continuous_actions=continuous, **env_kwargs
    )
    model_class = get_algorithm(spec.algorithm).load_class()
    return model_class(
        env=vec_env,
        seed=spec.seed,
        verbose=verbose,
        tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
        device=device,
        **entry.constructor_kwargs(),
    )


def make_eval_env(spec: RunSpec, entry: Any | None) -> Any:
    """A ``ParallelEnv`` of the run's task with the same kwargs (and action mode) as its training env."""
    from sb3_ranch.envs import make_parallel_env

    return make_parallel_env(spec.task, **_env_kwargs_of(spec, entry))


def tb_log_name(spec: RunSpec) -> str:
    """TensorBoard run name: ``<task>_<row>_seed<s>`` (SB3 appends ``_<n>``)."""
    return f"{spec.task}_{spec.algorithm}_seed{spec.seed}"


def train(
    spec: RunSpec, entry: Any, out: Path, options: TrainOptions = TrainOptions()
) -> tuple[Any, list[dict[str, float]]]:
    """Train a learner's run; save ``model.zip`` in its folder; return the model and its learning curve.

    On Ctrl-C the model is saved to ``interrupted.zip`` (and its replay buffer to
    ``interrupted_replay_buffer.pkl``) in the run folder and ``KeyboardInterrupt`` propagates (the run
    then has no result and is redone by the next ``compare``).
    """
    from stable_baselines3.common.callbacks import CallbackList

    from sb3_ranch.experiments.callbacks import (
        LearningCurveCallback,
        TaskMetricsCallback,
        checkpoint_callback,
        learn_saving_on_interrupt,
    )

    run_dir = out / "runs" / spec.run_id
    run_dir.mkdir(parents=True, exist_ok=True)
    tensorboard_log = Path(options.tensorboard_log or out / "tensorboard")
    model = build_model(spec, entry, tensorboard_log, options.verbose, options.device)
    callbacks: list[Any] = [TaskMetricsCallback()]
    curve_callback = None
    if spec.eval_freq > 0:
        curve_callback = LearningCurveCallback(
            make_eval_env(spec, entry), spec.eval_freq, spec.curve_episodes, seed=spec.eval_seed
        )
        callbacks.append(curve_callback)
    if spec.checkpoint_freq > 0:
        callbacks.append(
            checkpoint_callback(spec.checkpoint_freq, model.n_envs, run_dir / "checkpoints", "model")
        )
    learn_saving_on_interrupt(
        model,
        run_dir / "interrupted.zip",
        total_timesteps=spec.n_timesteps,
        callback=CallbackList(callbacks),
        tb_log_name=tb_log_name(spec),
        progress_bar=options.progress_bar,
    )
    model.save(run_dir / "model.zip")
    model.get_env().close()
    return model, [] if curve_callback is None else curve_callback.curve


def _versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    import sb3_ranch

    return {
        "sb3_ranch": sb3_ranch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "python": platform.python_version(),
    }


def execute_run(spec: RunSpec, out: Path, options: TrainOptions = TrainOptions()) -> dict[str, Any]:
    """Train (unless the row is the heuristic) and evaluate one run; return its result record (unwritten).

    :param spec: the run.
    :param out: the grid's output folder (the run's model, checkpoints and TensorBoard logs go below it).
    :param options: progress bar, verbosity, TensorBoard folder, device.
    """
    from sb3_ranch.experiments.evaluation import (
        evaluate,
        heuristic_policy,
        model_policy,
        summarize,
        timesteps_to_success,
    )

    row = get_algorithm(spec.algorithm)
    entry = _entry_of(spec)
    started, cpu_started = time.perf_counter(), time.process_time()
    curve: list[dict[str, float]] = []
    if row.is_heuristic:
        policy = heuristic_policy(spec.task)
    else:
        model, curve = train(spec, entry, Path(out), options)
        policy = model_policy(model)
    trained = time.perf_counter()
    eval_env = make_eval_env(spec, entry)
    episodes = evaluate(
        eval_env, policy, spec.eval_episodes, spec.eval_seed, n_trajectories=spec.n_trajectories
    )
    eval_env.close()
    evaluated = time.perf_counter()
    train_seconds = trained - started
    return {
        "run_id": spec.run_id,
        "spec": spec.to_dict(),
        "summary": {**summarize(episodes), "timesteps_to_80": timesteps_to_success(curve, 0.8)},
        "episodes": [{**e.to_dict(), "trajectory": None, "herd": None} for e in episodes],
        "trajectories": [e.to_dict()["trajectory"] for e in episodes if e.trajectory is not None],
        "herds": [e.to_dict()["herd"] for e in episodes if e.herd is not None],
        "curve": curve,
        **_inputs_record(spec, entry),
        "timing": {
            "train_seconds": train_seconds,
            "eval_seconds": evaluated - trained,
            "cpu_seconds": time.process_time() - cpu_started,  # this process, i.e. the run's own CPU time
            "timesteps_per_second": 0.0 if row.is_heuristic else spec.n_timesteps / max(train_seconds, 1e-9),
        },
        "versions": _versions(),
    }
