"""One run of the comparison: build the env and model of a resolved run, train, evaluate.

:func:`execute_run` is what a grid worker (``runner``) and ``sb3-ranch train`` call, with a run resolved
by :func:`sb3_ranch.experiments.spec.resolve_run`. It trains with SB3's
``learn`` plus the callbacks of :mod:`sb3_ranch.experiments.callbacks` (task metrics in TensorBoard,
learning curve, checkpoints; on Ctrl-C or SIGTERM a checkpoint is saved before the interrupt
propagates), saves ``model.zip``, then runs the greedy evaluation episodes on a ``ParallelEnv`` of the same
task and action mode and returns the result record (a JSON-ready dict).

A run folder with checkpoints of the same run (:mod:`sb3_ranch.experiments.checkpoints`) is resumed from
the newest usable one (:func:`restore_model`): model, optimizer, replay buffer, timesteps, schedules,
RNG states, learning curve and TensorBoard run as they were; the episodes in flight at the checkpoint
are begun afresh from :func:`resume_seed`. The result record:

``run_id``, ``spec``, ``summary`` (:func:`sb3_ranch.experiments.evaluation.summarize`), ``episodes`` (per
episode metrics), ``trajectories`` (robot positions of the first ``n_trajectories`` episodes),
``herds`` (their herd at the start and the end), ``curve`` (learning-curve points), ``hyperparameters``
(the validated file entry) and ``env_kwargs`` (:meth:`ResolvedRun.inputs`), ``timing`` (train / eval
wall seconds, the run's CPU seconds, timesteps per second: of this process's part of the training when
it resumed; the last checkpoint's write time), ``training`` (``num_timesteps``, ``resumed_from``, the
last checkpoint's size; ``None`` for the heuristic) and ``versions``.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import stable_baselines3
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure as configure_logger
from stable_baselines3.common.vec_env import VecEnv

import sb3_ranch
from sb3_ranch.algos.mappo import make_robot_state_vec_env
from sb3_ranch.envs.joint import make_joint_vec_env
from sb3_ranch.envs.vector import make_vec_env
from sb3_ranch.experiments.algorithms import trains_on_joint_env, trains_with_global_state
from sb3_ranch.experiments.callbacks import (
    CheckpointCallback,
    LearningCurveCallback,
    TaskMetricsCallback,
    learn_saving_on_interrupt,
)
from sb3_ranch.experiments.checkpoints import (
    CheckpointStore,
    TrainingState,
    capture_rng,
    read_files,
    write_files,
)
from sb3_ranch.experiments.evaluation import (
    evaluate,
    heuristic_policy,
    model_policy,
    paper_reward_env,
    summarize,
    timesteps_to_success,
)
from sb3_ranch.experiments.results import run_folder
from sb3_ranch.experiments.spec import ResolvedRun


@dataclass(frozen=True)
class TrainOptions:
    """How a learner's run is trained, apart from what it is (a :class:`ResolvedRun`): output and hardware.

    :param progress_bar: SB3's training progress bar.
    :param verbose: SB3 verbosity.
    :param tensorboard_log: TensorBoard folder (``None``: ``OUT/tensorboard``).
    :param device: torch device of the model (SB3's ``"auto"``: CUDA if there is one, else CPU).
    :param restart: start from timestep 0 even if the run folder has checkpoints of this run (they are
        deleted); ``False`` resumes from the newest usable one.
    :param keep_checkpoints: checkpoints kept per run, the newest (>= 1).
    :param announce_checkpoints: print the first checkpoint's size and write time.
    """

    progress_bar: bool = False
    verbose: int = 0
    tensorboard_log: Path | None = None
    device: str = "auto"
    restart: bool = False
    keep_checkpoints: int = 2
    announce_checkpoints: bool = True


@dataclass(frozen=True)
class Trained:
    """A learner's trained model and what its result records about the training.

    :param model: the model after ``n_timesteps``.
    :param curve: learning-curve points (those before a resume included).
    :param resumed_from: timesteps of the checkpoint the run resumed from (``None``: trained from 0).
    :param checkpoint_bytes: size of the last checkpoint written (``None``: none written).
    :param checkpoint_seconds: its write time in seconds.
    """

    model: BaseAlgorithm
    curve: list[dict[str, float]]
    resumed_from: int | None = None
    checkpoint_bytes: int | None = None
    checkpoint_seconds: float | None = None


def use_one_torch_thread() -> None:
    """One torch thread in this process: the 32x32 networks gain nothing from more, and parallel runs on a
    small CPU lose a lot to threads competing for its cores (measured: 5x the CPU time per timestep)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    torch.set_num_threads(1)


def make_train_env(run: ResolvedRun) -> VecEnv:
    """The vector env a learner's run trains on (seeded with the run's seed): parameter sharing (one SB3
    env per robot), for VDN, QMIX and MATD3 the joint env (one SB3 env per game copy), for MAPPO one env
    per robot observing the copy's global state too.

    :param run: a resolved learner run
    """
    if run.entry is None:
        raise ValueError(f"{run.spec.algorithm} is the scripted heuristic: it has no model")
    if trains_on_joint_env(run.model_class):  # VDN, QMIX, MATD3 learn from joint transitions: one per copy
        return make_joint_vec_env(
            run.spec.task, n_envs=run.entry.n_envs, seed=run.spec.seed, **run.env_kwargs
        )
    if trains_with_global_state(run.model_class):  # MAPPO: one env per robot, the copy's state beside
        return make_robot_state_vec_env(
            run.spec.task, n_envs=run.entry.n_envs, seed=run.spec.seed, **run.env_kwargs
        )
    env_kwargs = {key: value for key, value in run.env_kwargs.items() if key != "continuous_actions"}
    return make_vec_env(
        run.spec.task,
        n_envs=run.entry.n_envs,
        seed=run.spec.seed,
        continuous_actions=run.continuous_actions,
        **env_kwargs,
    )


def build_model(
    run: ResolvedRun, tensorboard_log: Path | None = None, verbose: int = 0, device: str = "auto"
) -> BaseAlgorithm:
    """The SB3 model of a learner's run on its vector env (seeded with the run's seed): parameter sharing
    (one SB3 env per robot), or for VDN, QMIX and MATD3 the joint env (one SB3 env per game copy).

    :param run: a resolved learner run
    :param tensorboard_log: TensorBoard folder (``None``: no TensorBoard)
    :param verbose: SB3 verbosity
    :param device: torch device
    :return: an instance of ``run.model_class``
    """
    if run.model_class is None or run.entry is None:
        raise ValueError(f"{run.spec.algorithm} is the scripted heuristic: it has no model")
    return run.model_class(
        env=make_train_env(run),
        seed=run.spec.seed,
        verbose=verbose,
        tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
        device=device,
        **run.entry.constructor_kwargs(),
    )


def checkpoint_store(run: ResolvedRun, out: Path, options: TrainOptions = TrainOptions()) -> CheckpointStore:
    """The store of the run's checkpoints, ``OUT/runs/<task>/<row>/seed_<s>/checkpoints/``; a checkpoint
    is resumed only by a run of the same spec and resolved inputs.

    :param run: a resolved learner run
    :param out: the grid's output folder
    :param options: how many checkpoints are kept and whether the first one is announced
    """
    announce = print if options.announce_checkpoints else None
    identity = {"spec": run.spec.to_dict(), **run.inputs()}
    folder = run_folder(out, run.spec) / "checkpoints"
    return CheckpointStore(folder, identity, options.keep_checkpoints, announce)


def resume_seed(seed: int, num_timesteps: int) -> int:
    """Seed of the episodes a resumed run begins afresh: derived from the run's seed and the checkpoint's
    timesteps, and at least ``2**31``, above every training and evaluation seed the tools use.

    :param seed: the run's seed
    :param num_timesteps: the checkpoint's timesteps
    """
    return 2**31 + int(np.random.SeedSequence([seed, num_timesteps]).generate_state(1)[0]) % 2**30


def restore_model(
    run: ResolvedRun, checkpoint: Path, tensorboard_log: Path, options: TrainOptions
) -> tuple[BaseAlgorithm, TrainingState]:
    """A learner's model as a checkpoint left it, on a new training env whose episodes begin afresh from
    :func:`resume_seed`, logging to the TensorBoard run it logged to.

    :param run: a resolved learner run
    :param checkpoint: a verified checkpoint folder of the run
    :param tensorboard_log: TensorBoard folder
    :param options: verbosity and device
    """
    assert run.model_class is not None
    env = make_train_env(run)
    try:
        model, state = read_files(
            run.model_class,
            checkpoint,
            env=env,
            device=options.device,
            tensorboard_log=str(tensorboard_log),
            verbose=options.verbose,
        )
    except BaseException:
        env.close()
        raise
    env.seed(resume_seed(run.spec.seed, model.num_timesteps))  # SB3's load reseeded it with the run's seed
    if state.tensorboard_run is not None:  # SB3 would number a new run folder; continue the same one
        formats = ["stdout", "tensorboard"] if options.verbose >= 1 else ["tensorboard"]
        model.set_logger(configure_logger(str(tensorboard_log / state.tensorboard_run), formats))
    return model, state


def train(run: ResolvedRun, out: Path, options: TrainOptions = TrainOptions()) -> Trained:
    """Train a learner's run, resuming from its newest usable checkpoint unless ``options.restart``; save
    ``model.zip`` in its folder.

    On Ctrl-C or SIGTERM a checkpoint is saved and ``KeyboardInterrupt`` propagates (the run then has no
    result; rerunning it resumes from that checkpoint).

    :param run: a resolved learner run
    :param out: the grid's output folder
    :param options: progress bar, verbosity, TensorBoard folder, device, checkpoints
    """
    spec = run.spec
    run_dir = run_folder(out, spec)
    run_dir.mkdir(parents=True, exist_ok=True)
    tensorboard_log = Path(options.tensorboard_log or out / "tensorboard")
    store = checkpoint_store(run, out, options)
    resumed = (
        None
        if options.restart
        else store.load_newest(lambda path: restore_model(run, path, tensorboard_log, options))
    )
    if resumed is None:
        store.clear()  # a restart, or checkpoints of another spec or all unusable
        model, state = build_model(run, tensorboard_log, options.verbose, options.device), TrainingState()
    else:
        (model, state), checkpoint = resumed
        print(f"resuming {spec.run_id} from {checkpoint} ({model.num_timesteps:,} timesteps)", flush=True)
    resumed_from = None if resumed is None else model.num_timesteps
    callbacks: list[BaseCallback] = [TaskMetricsCallback()]
    curve_callback = None
    if spec.eval_freq > 0:
        curve_callback = LearningCurveCallback(
            run.make_eval_env(),
            spec.eval_freq,
            spec.curve_episodes,
            seed=spec.eval_seed,
            robots_per_timestep=run.robots_per_timestep,
        )
        if "curve" in state.callbacks:
            curve_callback.load_state_dict(state.callbacks["curve"])
        callbacks.append(curve_callback)

    def save_checkpoint() -> Path:
        callback_states = {} if curve_callback is None else {"curve": curve_callback.state_dict()}
        logged_to = Path(model.logger.dir).name if model.logger.dir else None
        training_state = TrainingState(capture_rng(model), callback_states, logged_to)
        return store.save(model.num_timesteps, lambda folder: write_files(model, training_state, folder))

    if spec.checkpoint_freq > 0:
        callbacks.append(CheckpointCallback(spec.checkpoint_freq, save_checkpoint))
    try:
        learn_saving_on_interrupt(
            model,
            save_checkpoint,
            total_timesteps=max(spec.n_timesteps - model.num_timesteps, 0),
            callback=CallbackList(callbacks),
            tb_log_name=run.spec.tensorboard_name,
            reset_num_timesteps=resumed is None,
            progress_bar=options.progress_bar,
        )
    except KeyboardInterrupt:
        newest = store.complete()[:1]
        where = f"checkpoint {newest[0]}" if newest else "no checkpoint"
        print(f"interrupted at {model.num_timesteps:,} timesteps: {where}; rerun to resume", file=sys.stderr)
        raise
    model.save(run_dir / "model.zip")
    model.get_env().close()
    curve = [] if curve_callback is None else curve_callback.curve
    return Trained(model, curve, resumed_from, store.last_size, store.last_write_seconds)


def source_commit(source: Path | None = None) -> str | None:
    """The git commit of the ``sb3_ranch`` source, ``+dirty`` if it (or ``zoo_hparams/``) has uncommitted
    edits: the provenance every figure in ``docs/`` must carry.

    :param source: the package folder (default: the imported ``sb3_ranch``).
    :return: ``None`` unless the package sits in a git checkout of this project (an installed wheel).
    """
    source = Path(sb3_ranch.__file__).resolve().parent if source is None else Path(source)
    if not (source.parent / "pyproject.toml").is_file():  # a wheel inside some other repository
        return None

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=source, capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", ".", "../zoo_hparams")
    except (OSError, subprocess.SubprocessError):
        return None
    return commit + ("+dirty" if dirty else "")


def _versions() -> dict[str, str | None]:
    return {
        "sb3_ranch": sb3_ranch.__version__,
        "commit": source_commit(),
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "python": platform.python_version(),
    }


def _training_record(trained: Trained | None) -> dict[str, Any] | None:
    """What the result says about the training itself (``None`` for the heuristic)."""
    if trained is None:
        return None
    return {
        "num_timesteps": trained.model.num_timesteps,
        "resumed_from": trained.resumed_from,
        "checkpoint_bytes": trained.checkpoint_bytes,
    }


def execute_run(run: ResolvedRun, out: Path, options: TrainOptions = TrainOptions()) -> dict[str, Any]:
    """Train (unless the row is the heuristic) and evaluate one run; return its result record (unwritten).

    :param run: the run, resolved by :func:`sb3_ranch.experiments.spec.resolve_run`.
    :param out: the grid's output folder (the run's model, checkpoints and TensorBoard logs go below it).
    :param options: progress bar, verbosity, TensorBoard folder, device.
    """
    spec = run.spec
    started, cpu_started = time.perf_counter(), time.process_time()
    trained = None
    if run.is_heuristic:
        policy = heuristic_policy(spec.task, run.controller)
    else:
        trained = train(run, Path(out), options)
        policy = model_policy(trained.model)
    curve = [] if trained is None else trained.curve
    train_ended = time.perf_counter()
    eval_env, paper_env = run.make_eval_env(), paper_reward_env(spec.task, run.env_kwargs)
    episodes = evaluate(
        eval_env,
        policy,
        spec.eval_episodes,
        spec.eval_seed,
        n_trajectories=spec.n_trajectories,
        paper_env=paper_env,
    )
    eval_env.close()
    paper_env.close()
    evaluated = time.perf_counter()
    train_seconds = train_ended - started
    trained_timesteps = 0 if trained is None else trained.model.num_timesteps - (trained.resumed_from or 0)
    return {
        "run_id": spec.run_id,
        "spec": spec.to_dict(),
        "summary": {**summarize(episodes), "timesteps_to_80": timesteps_to_success(curve, 0.8)},
        "episodes": [{**e.to_dict(), "trajectory": None, "herd": None} for e in episodes],
        "trajectories": [e.to_dict()["trajectory"] for e in episodes if e.trajectory is not None],
        "herds": [e.to_dict()["herd"] for e in episodes if e.herd is not None],
        "curve": curve,
        **run.inputs(),
        "timing": {
            "train_seconds": train_seconds,
            "eval_seconds": evaluated - train_ended,
            "cpu_seconds": time.process_time() - cpu_started,  # this process, i.e. the run's own CPU time
            "timesteps_per_second": trained_timesteps / max(train_seconds, 1e-9),
            "checkpoint_write_seconds": None if trained is None else trained.checkpoint_seconds,
        },
        "training": _training_record(trained),
        "versions": _versions(),
    }
