"""Scaling: SB3 timesteps per CPU-second against env copies, robots and cattle, vector env and training.

Usage::

    python benchmarks/bench_scaling.py [--tasks patrol interception herding]
                                       [--train-tasks patrol interception herding]
                                       [--n-envs 1 4 16 64] [--robots 1 3 6 10] [--cattle-factors 1 2 4 8]
                                       [--vector-steps 150] [--repeats 3] [--chunk 3072] [--rounds 3]
                                       [--seed 0] [--figure docs/figures/scaling.png]

Every point is a task's entry of ``zoo_hparams/iddqn.yml`` (its env kwargs: the default training env) with
one quantity changed, timed in CPU time of this process (``time.process_time``, one torch thread); a
timestep is one robot decision, so one vector step of ``n`` copies of ``m`` robots is ``n * m`` timesteps.

- **Vector env**: ``make_vec_env`` with SB3's ``VecMonitor``, the path a training run steps, under seeded
  random actions, ``--vector-steps`` vector steps per point (every copy plays the same number of decisions,
  resets included). Against ``--n-envs`` copies; and at the file's number of copies against ``--robots``
  and against the default herd times ``--cattle-factors``.
- **Training**: the IDDQN model ``sb3-ranch train --algo IDDQN --task T`` builds with only ``n_envs``
  changed, first trained untimed for ``learning_starts + --chunk`` timesteps (the buffer filled, the
  kernels loaded), then timed over ``--rounds`` further ``learn(--chunk)`` calls, all models of a task
  alternated round by round (the order reversed every other round). Two gradient schedules: ``file``
  keeps the file's ``train_freq`` and ``gradient_steps``, which count vector steps, so the gradient steps
  per timestep fall as 1 / ``n_envs``; ``per-timestep`` scales ``gradient_steps`` (or, where that is no
  integer, ``train_freq``) to keep the file's gradient steps per timestep at every ``n_envs``. The target
  update stays the file's ``target_update_interval`` (SB3: at most one per vector step). The timed chunks
  run at the file's final exploration rate (each ``learn`` call restarts SB3's schedule over its own
  chunk, which starts past the schedule's decay).

Each rate is the median over ``--repeats`` (vector env) or ``--rounds`` (training); each ratio is the
median of per-repeat ratios against the sweep's reference (one copy; the default team) timed in the same
repeat, seconds apart, so a loaded machine's drift enters the ratios less than the rates.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import sys
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import torch
from bench_envs import time_vec_env
from bench_floor import build

from sb3_ranch.envs import TASKS
from sb3_ranch.experiments.env_entry import env_options
from sb3_ranch.experiments.hparams import HyperparamEntry, load_entry
from sb3_ranch.experiments.training import source_commit
from sb3_ranch.tasks import env_id_of

ALGO = "IDDQN"
SCHEDULES = ("file", "per-timestep")
#: the figure's line style of each measurement (a task keeps its colour)
STYLES = {"vector env": "-", f"{ALGO}, file schedule": "--", f"{ALGO}, per-timestep schedule": ":"}


@dataclass
class Curve:
    """A sweep's SB3 timesteps per CPU-second, one rate per repeat at each point; ratios are per repeat
    against ``reference`` (a point of the same sweep)."""

    task: str
    label: str
    reference: int
    rates: dict[int, list[float]] = field(default_factory=dict)

    def add(self, point: int, rate: float) -> None:
        self.rates.setdefault(point, []).append(rate)

    def rate(self, point: int) -> float:
        return statistics.median(self.rates[point])

    def ratio(self, point: int) -> float:
        pairs = zip(self.rates[point], self.rates[self.reference], strict=True)
        return statistics.median(rate / reference for rate, reference in pairs)


def default_env_kwargs(task: str) -> dict[str, Any]:
    """The file's env kwargs with the team made explicit (``n_robots``, ``n_cattle``)."""
    options = env_options(task)
    team = {"n_robots": options["n_robots"], "n_cattle": options["n_cattle"]}
    return {**team, **load_entry(ALGO.lower(), env_id_of(task)).env_kwargs}


def vector_rate(task: str, n_envs: int, env_kwargs: dict[str, Any], steps: int, seed: int) -> float:
    """SB3 timesteps per CPU-second of ``make_vec_env`` (with ``VecMonitor``) under random actions."""
    env_steps = time_vec_env(task, n_envs, steps, seed, monitor=True, **env_kwargs)
    return env_steps * env_kwargs["n_robots"]


def measure_vector(task: str, args: argparse.Namespace) -> dict[str, Curve]:
    """The vector env's curves against copies, robots and cattle, every point timed once per repeat."""
    kwargs, copies = default_env_kwargs(task), load_entry(ALGO.lower(), env_id_of(task)).n_envs
    curves = {
        "copies": Curve(task, f"{task}, vector env", args.n_envs[0]),
        "robots": Curve(task, f"{task}, vector env", kwargs["n_robots"]),
        "cattle": Curve(task, f"{task}, vector env", kwargs["n_cattle"]),
    }
    time_vec_env(task, 1, 10, args.seed, **kwargs)  # load numba's cached kernels before any clock
    for repeat in range(args.repeats):
        seed = args.seed + repeat
        for n_envs in args.n_envs:
            curves["copies"].add(n_envs, vector_rate(task, n_envs, kwargs, args.vector_steps, seed))
        for n_robots in args.robots:
            team = {**kwargs, "n_robots": n_robots}
            curves["robots"].add(n_robots, vector_rate(task, copies, team, args.vector_steps, seed))
        for factor in args.cattle_factors:
            herd = {**kwargs, "n_cattle": factor * kwargs["n_cattle"]}
            curves["cattle"].add(herd["n_cattle"], vector_rate(task, copies, herd, args.vector_steps, seed))
    return curves


def schedule_of(entry: HyperparamEntry, schedule: str, n_envs: int) -> dict[str, int]:
    """``train_freq`` and ``gradient_steps`` at ``n_envs`` copies: the file's (``file``), or the file's
    gradient steps per timestep (``per-timestep``: ``gradient_steps`` scaled, else ``train_freq``)."""
    train_freq, gradient_steps = entry.model_kwargs["train_freq"], entry.model_kwargs["gradient_steps"]
    if schedule == "file":
        return {"train_freq": train_freq, "gradient_steps": gradient_steps}
    per_vector_step = Fraction(gradient_steps * n_envs, train_freq * entry.n_envs)
    if (per_vector_step * train_freq).denominator == 1:
        return {"train_freq": train_freq, "gradient_steps": int(per_vector_step * train_freq)}
    return {"train_freq": per_vector_step.denominator, "gradient_steps": per_vector_step.numerator}


def measure_training(task: str, args: argparse.Namespace) -> tuple[dict[str, Curve], dict[tuple, dict]]:
    """Each schedule's curve against copies, and each model's schedule, keyed by (schedule, n_envs)."""
    entry = load_entry(ALGO.lower(), env_id_of(task))
    schedules = {(s, n): schedule_of(entry, s, n) for s in SCHEDULES for n in args.n_envs}
    models = {}
    for (schedule, n_envs), settings in schedules.items():
        model, _, _ = build(ALGO, task, args.seed, 0, {"n_envs": n_envs, **settings})
        model.learn(model.learning_starts + args.chunk)  # untimed: past learning_starts, kernels loaded
        models[schedule, n_envs] = model
    curves = {s: Curve(task, f"{task}, {ALGO}, {s} schedule", args.n_envs[0]) for s in SCHEDULES}
    keys = list(models)
    for round_ in range(args.rounds):
        for key in keys if round_ % 2 == 0 else keys[::-1]:
            model, before = models[key], models[key].num_timesteps
            gc.collect()
            start = time.process_time()
            model.learn(args.chunk, reset_num_timesteps=False)
            curves[key[0]].add(key[1], (model.num_timesteps - before) / (time.process_time() - start))
    return curves, schedules


def print_table(axis: str, points: list[int], curves: list[Curve], reference: str) -> None:
    cells = [f"{curve.label}: timesteps / CPU-s | x {reference}" for curve in curves]
    print(f"| {axis} | " + " | ".join(cells) + " |")
    print("| --- " * (1 + 2 * len(curves)) + "|")
    for point in points:
        cells = [f"{curve.rate(point):.0f} | {curve.ratio(point):.2f}" for curve in curves]
        print(f"| {point} | " + " | ".join(cells) + " |")
    print()


def write_figure(panels: dict[str, list[tuple[Curve, str]]], path: Path, caption: str) -> None:
    """One log-log panel per sweep of (curve, measurement) lines: colour by task, style by measurement."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    colours = dict(zip(TASKS, ("tab:blue", "tab:orange", "tab:green"), strict=True))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.6), sharey=True)
    for ax, (xlabel, lines) in zip(axes, panels.items(), strict=True):
        for curve, measurement in lines:
            points = sorted(curve.rates)
            rates = [curve.rate(point) for point in points]
            ax.plot(points, rates, STYLES[measurement], color=colours[curve.task], marker="o", ms=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(points, [str(point) for point in points])
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("SB3 timesteps per CPU-second")
    drawn = {item for lines in panels.values() for curve, kind in lines for item in (curve.task, kind)}
    handles = [Line2D([], [], color=colours[task], label=task) for task in TASKS if task in drawn]
    handles += [Line2D([], [], color="k", ls=STYLES[kind], label=kind) for kind in STYLES if kind in drawn]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8, frameon=False)
    fig.text(0.01, 0.01, caption, fontsize=7)
    fig.tight_layout(rect=(0, 0.07, 1, 0.94))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS, help="vector env sweeps")
    parser.add_argument("--train-tasks", nargs="*", default=list(TASKS), choices=TASKS, help="IDDQN runs")
    parser.add_argument("--n-envs", nargs="+", type=int, default=[1, 4, 16, 64], help="copies (first: ref.)")
    parser.add_argument("--robots", nargs="+", type=int, default=[1, 3, 6, 10], help="must hold the file's")
    parser.add_argument("--cattle-factors", nargs="+", type=int, default=[1, 2, 4, 8], help="must hold 1")
    parser.add_argument("--vector-steps", type=int, default=150, help="vector steps per vector env point")
    parser.add_argument("--repeats", type=int, default=3, help="timed repeats of every vector env point")
    parser.add_argument("--chunk", type=int, default=3072, help="SB3 timesteps per timed learn call")
    parser.add_argument("--rounds", type=int, default=3, help="timed learn calls per training point")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--figure", type=Path, default=Path("docs/figures/scaling.png"))
    args = parser.parse_args()
    if 1 not in args.cattle_factors or min(args.vector_steps, args.repeats, args.chunk, args.rounds) < 1:
        parser.error("--cattle-factors must hold 1; --vector-steps, --repeats, --chunk, --rounds: >= 1")
    if any(default_env_kwargs(task)["n_robots"] not in args.robots for task in args.tasks):
        parser.error("--robots must hold the file's n_robots of every task (the reference team)")
    torch.set_num_threads(1)
    load = os.getloadavg()[0]
    vector = {task: measure_vector(task, args) for task in args.tasks}
    training = {task: measure_training(task, args) for task in args.train_tasks}
    loads = f"load average {load:.1f} / {os.getloadavg()[0]:.1f} at start / end on {os.cpu_count()} cores"
    commit = source_commit() or "unknown commit"
    print(f"CPU time of this process, one torch thread, niceness {os.nice(0)}; {loads}")
    if load >= 1.0:  # a 1-minute average: this process had hardly started when it was read
        print("measured under load: other processes shared the cores (read the ratios, not the rates)")
    print(f"commit {commit}; env kwargs: zoo_hparams/{ALGO.lower()}.yml; seed {args.seed}\n")

    print(f"Vector env (make_vec_env, VecMonitor): {args.vector_steps} vector steps x {args.repeats}\n")
    print_table("n_envs", args.n_envs, [vector[t]["copies"] for t in args.tasks], f"n_envs={args.n_envs[0]}")
    print_table("robots", args.robots, [vector[t]["robots"] for t in args.tasks], "the file's team")
    herds = {t: [f * default_env_kwargs(t)["n_cattle"] for f in args.cattle_factors] for t in args.tasks}
    if len({tuple(h) for h in herds.values()}) == 1:  # one default herd: one table
        print_table("cattle", herds[args.tasks[0]], [vector[t]["cattle"] for t in args.tasks], "default herd")
    for task, (curves, schedules) in training.items():
        print(f"{ALGO} training, {task}: {args.rounds} timed rounds of learn({args.chunk}) per point")
        robots = default_env_kwargs(task)["n_robots"]
        for (schedule, n_envs), settings in schedules.items():
            per_timestep = settings["gradient_steps"] / (settings["train_freq"] * n_envs * robots)
            print(
                f"  {schedule}, n_envs={n_envs}: train_freq={settings['train_freq']} vector steps, "
                f"gradient_steps={settings['gradient_steps']}: {per_timestep:.4f} gradient steps per timestep"
            )
        print()
        print_table("n_envs", args.n_envs, list(curves.values()), f"n_envs={args.n_envs[0]}")

    panels = {
        "env copies (n_envs)": [(vector[t]["copies"], "vector env") for t in args.tasks],
        "robots per copy (the file's copies)": [(vector[t]["robots"], "vector env") for t in args.tasks],
        "cattle per copy (the file's copies)": [(vector[t]["cattle"], "vector env") for t in args.tasks],
    }
    for curves, _ in training.values():
        panels["env copies (n_envs)"] += [(curves[s], f"{ALGO}, {s} schedule") for s in SCHEDULES]
    caption = (
        f"python benchmarks/bench_scaling.py {' '.join(sys.argv[1:])}\n{commit[:12]}, seed {args.seed}, "
        f"medians of {args.repeats} repeats / {args.rounds} rounds; CPU time of one process on a loaded "
        f"machine ({loads})"
    )
    write_figure(panels, args.figure, caption)
    print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
