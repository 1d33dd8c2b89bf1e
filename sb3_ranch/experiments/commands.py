"""What each ``sb3-ranch`` subcommand does (argument parsing lives in :mod:`sb3_ranch.experiments.cli`)."""

from __future__ import annotations

import argparse
import json
from typing import Any

import imageio.v2 as imageio
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.episodes import Policy, run_episode
from sb3_ranch.experiments import charts, evaluation
from sb3_ranch.experiments.algorithms import get_algorithm
from sb3_ranch.experiments.env_entry import check_env_kwargs
from sb3_ranch.experiments.evaluation import heuristic_policy, model_policy
from sb3_ranch.experiments.hparams import load_entry
from sb3_ranch.experiments.presets import grid_specs, load_preset
from sb3_ranch.experiments.report import write_report
from sb3_ranch.experiments.results import (
    check_output_folder,
    load_finished,
    result_beside,
    result_path,
    run_folder,
    write_json_atomic,
)
from sb3_ranch.experiments.runner import resolve_grid, run_grid
from sb3_ranch.experiments.sources import Layer, format_settings, run_settings
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.tables import record_tables, rewrite_marked
from sb3_ranch.experiments.training import TrainOptions, execute_run, use_one_torch_thread
from sb3_ranch.tasks import env_id_of

DEFAULT_EVAL_EPISODES = 10


def print_json(data: Any) -> None:
    """Print ``data`` as indented JSON (``NaN`` kept, as Python's json writes it)."""
    print(json.dumps(data, indent=1))


def _env_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    return dict(args.env_kwarg)


def _first_seed(args: argparse.Namespace) -> int:
    """``--seed``, else the first evaluation seed of the run beside the model (so ``evaluate`` repeats the
    report's episodes), else 0."""
    if args.seed is not None:
        return args.seed
    spec = result_beside(args.model).get("spec") if args.model is not None else None
    return RunSpec(**spec).eval_seed if spec else 0


def _train_spec(args: argparse.Namespace) -> RunSpec:
    """The run of ``sb3-ranch train``: budgets from the flags, else the preset, else the YAML / defaults."""
    preset = load_preset(args.preset) if args.preset else None
    row = get_algorithm(args.algo)
    if args.timesteps is not None:
        timesteps = args.timesteps
    elif preset is not None:
        timesteps = preset.budget(args.task)
    else:  # the file's budget (the run itself is resolved by execute_run's caller)
        timesteps = load_entry(row.hparams_key, env_id_of(args.task), path=args.hparams).n_timesteps

    def pick(flag: Any, preset_field: str, default: Any) -> Any:
        if flag is not None:
            return flag
        return getattr(preset, preset_field) if preset is not None else default

    return RunSpec(
        algorithm=row.name,
        task=args.task,
        seed=args.seed,
        n_timesteps=timesteps,
        eval_episodes=pick(args.eval_episodes, "eval_episodes", DEFAULT_EVAL_EPISODES),
        eval_freq=pick(args.eval_freq, "eval_freq", 0),
        curve_episodes=pick(None, "curve_episodes", 3),
        env_kwargs={**(dict(preset.env_kwargs) if preset else {}), **_env_kwargs(args)},
        hyperparameters=preset.overrides_for(args.algo) if preset else {},
        checkpoint_freq=pick(args.checkpoint_freq, "checkpoint_freq", 0),
        hparams_path=None if args.hparams is None else str(args.hparams),
    )


def _train_options(args: argparse.Namespace, **fields: Any) -> TrainOptions:
    """``--restart`` and ``--keep-checkpoints`` (of ``train`` and ``compare``) plus ``fields``."""
    return TrainOptions(restart=args.restart, keep_checkpoints=args.keep_checkpoints, **fields)


def _train_layers(args: argparse.Namespace) -> list[Layer]:
    """The layers ``_train_spec`` puts into the spec, named for ``--print-config``."""
    layers: list[Layer] = []
    if args.preset:
        preset = load_preset(args.preset)
        label = f"preset {preset.name}" + (" (paper_settings)" if preset.paper_settings else "")
        layers += [(label, preset.overrides_for(args.algo)), (label, {"env_kwargs": dict(preset.env_kwargs)})]
    return [*layers, ("--env-kwarg", {"env_kwargs": _env_kwargs(args)})]


def train(args: argparse.Namespace) -> int:
    """``sb3-ranch train``: one run, its model, its result and TensorBoard logs; a finished run of the
    same spec is reported, an unfinished one resumed from its newest checkpoint (unless ``--restart``).
    ``--print-config``: the run's resolved values and where each comes from, then nothing else."""
    spec = _train_spec(args)
    run = resolve_run(spec)  # bad overrides or env kwargs fail here, before any path is printed
    if args.print_config:
        print(format_settings(run, run_settings(run, _train_layers(args))))
        return 0
    tensorboard = args.tensorboard_log or args.out / "tensorboard"
    check_output_folder("--out", args.out)
    check_output_folder("--tensorboard-log", tensorboard)
    finished = None if args.restart else load_finished(args.out, run)
    if finished is not None:
        print(f"{spec.run_id} is finished: {result_path(args.out, spec)} (--restart trains it again)")
        print_json({"run": spec.run_id, **finished["summary"]})
        return 0
    use_one_torch_thread()
    run_dir = run_folder(args.out, spec)
    print(f"training {spec.algorithm} on {spec.task} (seed {spec.seed}) for {spec.n_timesteps:,} timesteps")
    print(f"model and checkpoints: {run_dir}; TensorBoard: tensorboard --logdir {tensorboard}")
    options = _train_options(
        args,
        progress_bar=not args.no_progress_bar,
        verbose=args.verbose,
        tensorboard_log=args.tensorboard_log,
        device=args.device,
    )
    result = execute_run(run, args.out, options)
    write_json_atomic(result_path(args.out, spec), result)
    print_json({"run": spec.run_id, **result["summary"]})
    return 0


def _policy_and_env(
    args: argparse.Namespace, render_mode: str | None = None
) -> tuple[Policy, ParallelEnv, str, dict[str, Any]]:
    """The policy (model or heuristic), a matching ``ParallelEnv``, a label for ``evaluate``/``record`` and
    the env's kwargs."""
    use_one_torch_thread()
    if args.heuristic:
        env_kwargs = check_env_kwargs(args.task, _env_kwargs(args))
        env = make_parallel_env(args.task, render_mode=render_mode, **env_kwargs)
        return heuristic_policy(args.task), env, "Heuristic", env_kwargs
    if args.algo is None:
        raise ValueError("--algo is required with --model (it picks the class that loads the model)")
    if not args.model.is_file():
        raise FileNotFoundError(f"model file not found: {args.model}")
    row, run = get_algorithm(args.algo), result_beside(args.model)
    trained = run.get("spec", {})
    if trained.get("algorithm", row.name) != row.name:
        raise ValueError(
            f"--algo {args.algo}: {args.model} was trained as {trained['algorithm']} (its result.json)"
        )
    if trained.get("task", args.task) != args.task:
        raise ValueError(
            f"--task {args.task}: {args.model} was trained on {trained['task']} (its result.json)"
        )
    try:
        model = row.model_class.load(args.model, device="cpu")
    except Exception as error:  # a zip of another algorithm family, or not an SB3 model at all
        raise ValueError(f"cannot load {args.model} as {row.name}: {type(error).__name__}: {error}") from None
    env_kwargs = {**(run.get("env_kwargs") or {}), **_env_kwargs(args)}
    env_kwargs["continuous_actions"] = isinstance(model.action_space, spaces.Box)
    env_kwargs = check_env_kwargs(args.task, env_kwargs)
    env = make_parallel_env(args.task, render_mode=render_mode, **env_kwargs)
    return model_policy(model), env, row.name, env_kwargs


def evaluate(args: argparse.Namespace) -> int:
    """``sb3-ranch evaluate``: greedy metrics over N episodes."""
    policy, env, label, env_kwargs = _policy_and_env(args)
    paper_env = evaluation.paper_reward_env(args.task, env_kwargs)  # rescores shaped episodes (eqs. 8-10)
    episodes = evaluation.evaluate(env, policy, args.episodes, _first_seed(args), paper_env=paper_env)
    env.close()
    paper_env.close()
    summary = {"algorithm": label, "task": args.task, **evaluation.summarize(episodes)}
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(summary, indent=1), encoding="utf-8")
    print_json(summary)
    return 0


def compare(args: argparse.Namespace) -> int:
    """``sb3-ranch compare``: the preset's grid (resuming), then the report."""
    preset = load_preset(args.preset)
    if args.address is not None and args.backend != "ray":
        raise ValueError("--address needs --backend ray")
    runs = resolve_grid(grid_specs(preset))  # a bad preset fails here, before preset.json is replaced
    check_output_folder("--out", args.out)
    print(f"preset {preset.name}: {len(runs)} runs, {args.jobs} job(s), {args.backend} backend -> {args.out}")
    write_json_atomic(args.out / "preset.json", preset.to_dict())
    run_grid(
        runs,
        args.out,
        jobs=args.jobs,
        backend=args.backend,
        address=args.address,
        progress=not args.no_progress,
        options=_train_options(args, announce_checkpoints=False),
    )
    if not args.no_report:
        print(f"report: {write_report(args.out)}")
    return 0


def report(args: argparse.Namespace) -> int:
    """``sb3-ranch report``: tables and figures from saved results."""
    folder = args.dir or args.out  # exactly one of them (a required mutually exclusive group)
    if not folder.is_dir():
        raise FileNotFoundError(f"no such folder: {folder}")
    print(f"report: {write_report(folder)}")
    return 0


def tables(args: argparse.Namespace) -> int:
    """``sb3-ranch tables``: print the record's tables, or rewrite / check the marked ones of docs pages."""
    built = record_tables(args.record)
    pages = args.write or args.check
    if not pages:
        for name, text in built.items():
            print(f"<!-- table:{name} -->\n{text}\n<!-- /table:{name} -->\n")
        return 0
    stale = []
    for page in pages:
        text = page.read_text(encoding="utf-8")
        rewritten, names = rewrite_marked(text, built)
        if rewritten != text:
            stale.append(str(page))
            if args.write:
                page.write_text(rewritten, encoding="utf-8")
        print(f"{page}: {len(names)} marked table(s){', rewritten' if rewritten != text else ', up to date'}")
    return 1 if args.check and stale else 0


def record(args: argparse.Namespace) -> int:
    """``sb3-ranch record``: one greedy episode as GIF/MP4 plus its trajectory plot."""
    if args.out.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"--out must end in .gif or .mp4, got {args.out.name!r}")
    policy, env, label, _ = _policy_and_env(args, render_mode="rgb_array")
    frames: list[Any] = []
    seed = _first_seed(args)
    episode = run_episode(
        env, policy, seed, record_trajectory=True, on_step=lambda e: frames.append(e.render())
    )
    size = float(env.unwrapped.world.size)
    scene = env.unwrapped.scene()  # at the episode's end: visited waypoints are green
    env.close()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if args.out.suffix.lower() == ".gif":
        imageio.mimsave(args.out, frames, duration=1000 / args.fps, loop=0)
    else:
        imageio.mimsave(args.out, frames, fps=args.fps, macro_block_size=1)
    trajectory_path = args.trajectory or args.out.with_suffix(".png")
    title = f"{args.task}, seed {seed}: {'success' if episode.success else 'no success'}"
    charts.trajectories(
        {label: episode.trajectory}, trajectory_path, title, size, {label: episode.herd}, {label: scene}
    )
    print_json(
        {
            "video": str(args.out),
            "trajectory": str(trajectory_path),
            "frames": len(frames),
            "success": episode.success,
            "team_return": episode.team_return,
        }
    )
    return 0
