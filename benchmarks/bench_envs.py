"""Env speed: steps/s of each ranch task, raw and through the vector factory, next to mpe2 in the same run.

Usage::

    python benchmarks/bench_envs.py [--steps 3000] [--repeats 3] [--chunk 200] [--n-envs 4] [--n-cattle 20]
                                    [--tuned]
    python benchmarks/bench_envs.py --growth [--steps 1000] [--repeats 3]
    python benchmarks/bench_envs.py --reference CHECKOUT [--steps 2000] [--repeats 7] [--chunk 100]

"Raw" is ``ParallelEnv.step`` with uniformly random actions for all robots (drawn before the timed loop),
resets included when an episode ends; one env step moves every robot once. "Vector" is
``make_vec_env(task, n_envs)`` stepped with random action arrays, reported in env steps/s (vector steps x
``n_envs``) and SB3 timesteps/s (x ``n_robots``); "factory us/env step" is what the vector layers (SuperSuit
and ours) add to one env step, ``1/vector - 1/raw``, and "vector overhead" the same as a share of the raw
step, ``raw/vector - 1``. The vector runs are timed apart from the raw runs, on other trajectories, and
on this project's VM the same step costs up to 1.5x more from one run to the next, so these two columns
are a rough figure; the vector path's own cost (target <= 10 %) is ``bench_vector.py``'s, which
times the copies' steps from inside the same run. The references, mpe2 ``simple_tag_v4`` (4 agents,
2 obstacles) and ``simple_spread_v4`` (3 agents), run with the same ``max_cycles`` in the same process, in
round robin with the ranch envs, so the ratios hold on any machine. Target: every ranch task >= 4x
``simple_tag_v4`` raw steps/s with 20 cattle. ``--tuned`` runs the ranch tasks with the learnable settings
of ``zoo_hparams`` (shaped reward, decision interval 5 / 10, agent id and role target; one env step is then
one decision of 5 / 10 control steps, so the ratio to ``simple_tag`` is not the target's). ``--growth``
prints the herding step (3 and 10 robots) for 20 / 50 / 100 / 200 cattle, in us per env step and relative
to 20 cattle (target: 200 cattle <= ~3x 20), next to ``simple_tag_v4``. Each figure is the median over
``--repeats`` timed runs, timed in CPU time of this process (``time.process_time``), so other jobs on a
shared machine do not enter it. In a raw run every env of the table steps ``--steps`` times in turns of
``--chunk`` steps (round robin; on this project's VM the same code runs up to 1.5x slower from one second
to the next, and turns of 0.04-0.2 s let that hit every env alike). Each turn starts after ``gc.collect()``,
so that the cyclic garbage of the other envs (every pymunk body is a reference cycle) is not collected on
its clock; what the env under test leaves behind while it runs stays on it.

``--reference CHECKOUT`` times this tree's raw step against another checkout's (imported in the same
process, ``_reference_tree.py``) at the env kwargs of ``zoo_hparams/iddqn.yml`` (the default training
env), the two envs of a task in alternated turns of ``--chunk`` steps on the same seeds and actions. It
prints per task the speed-up (reference CPU time / this tree's) of every repeat, their median and range, and
whether seeded episodes (random and heuristic actions, seeds 0 and 1) give the same bits in both trees.
"""

from __future__ import annotations

import argparse
import functools
import gc
import importlib
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from _reference_tree import import_reference
from gymnasium import spaces
from mpe2 import simple_spread_v4, simple_tag_v4
from pettingzoo import ParallelEnv

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs.fingerprint import TUNED, episode_digest, seeded_policy
from sb3_ranch.envs.vector import make_vec_env
from sb3_ranch.experiments.hparams import load_entry
from sb3_ranch.tasks import env_id_of

TARGET_RATIO = 4.0
GROWTH_CATTLE = (20, 50, 100, 200)
GROWTH_ROBOTS = (3, 10)


def random_actions(space: spaces.Space, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """``shape`` uniformly random actions of ``space`` (Discrete or Box), drawn outside the timed loop."""
    if isinstance(space, spaces.Discrete):
        return space.start + rng.integers(space.n, size=shape)
    return rng.uniform(space.low, space.high, size=(*shape, *space.shape)).astype(space.dtype)


class RawRun:
    """One ``ParallelEnv`` stepped with random actions drawn up front (``n_steps`` of them), in chunks,
    resetting at episode ends; :meth:`advance` returns the CPU time of the next chunk."""

    def __init__(self, env: ParallelEnv, n_steps: int, seed: int) -> None:
        self.env, self.agents, self.position = env, list(env.possible_agents), 0
        self.actions = [
            random_actions(env.action_space(agent), (n_steps,), np.random.default_rng(seed + i))
            for i, agent in enumerate(self.agents)
        ]
        env.reset(seed=seed)

    def advance(self, n_steps: int) -> float:
        env, agents, actions = self.env, self.agents, self.actions
        start = time.process_time()
        for step in range(self.position, self.position + n_steps):
            _, _, terminations, truncations, _ = env.step(
                {agent: actions[i][step] for i, agent in enumerate(agents)}
            )
            if any(terminations.values()) or any(truncations.values()):
                env.reset()
        self.position += n_steps
        return time.process_time() - start


def time_raw_interleaved(benches: list[Bench], args: argparse.Namespace, seed: int) -> None:
    """Raw env steps/s of every bench, appended to its ``raw``: all envs step ``args.steps`` each, in
    chunks of ``args.chunk`` steps taken in turn, so a change of the machine's speed hits them alike."""
    runs = [RawRun(bench.make(**bench.kwargs), args.steps, seed) for bench in benches]
    seconds = [0.0] * len(runs)
    for start in range(0, args.steps, args.chunk):
        for index, run in enumerate(runs):
            gc.collect()  # not the garbage of the other envs' chunks
            seconds[index] += run.advance(min(args.chunk, args.steps - start))
    for bench, cpu in zip(benches, seconds, strict=True):
        bench.raw.append(args.steps / cpu)


def time_vec_env(
    task: str | Callable[..., ParallelEnv],
    n_envs: int,
    n_steps: int,
    seed: int,
    monitor: bool = False,
    **env_kwargs: Any,
) -> float:
    """Env steps/s (vector steps x ``n_envs``) of ``make_vec_env(task, n_envs)`` under random actions
    (``monitor``: with SB3's ``VecMonitor``, as in training)."""
    vec_env = make_vec_env(task, n_envs=n_envs, seed=seed, monitor=monitor, **env_kwargs)
    actions = random_actions(vec_env.action_space, (n_steps, vec_env.num_envs), np.random.default_rng(seed))
    vec_env.reset()
    gc.collect()
    start = time.process_time()
    for step in range(n_steps):
        vec_env.step(actions[step])
    rate = n_envs * n_steps / (time.process_time() - start)
    vec_env.close()
    return rate


@dataclass
class Bench:
    """One env under test and its timed runs (env steps/s); ``vector`` is ``None`` if not measured."""

    name: str
    make: Callable[..., ParallelEnv]
    kwargs: dict[str, Any]
    raw: list[float] = field(default_factory=list)
    vector: list[float] | None = None

    def time_vector(self, args: argparse.Namespace, seed: int) -> None:
        if self.vector is not None:
            vector_steps = args.steps // args.n_envs
            self.vector.append(time_vec_env(self.make, args.n_envs, vector_steps, seed, **self.kwargs))

    def cells(self, reference: float) -> list[str]:
        raw = statistics.median(self.raw)
        cells = [self.name, f"{raw:.0f}", f"{raw / reference:.2f}"]
        if self.vector is None:
            return [*cells, "-", "-", "-", "-", "-"]
        vector, n_robots = statistics.median(self.vector), len(self.make(**self.kwargs).possible_agents)
        overhead_us = 1e6 / vector - 1e6 / raw
        return [
            *cells,
            f"{vector:.0f}",
            f"{vector * n_robots:.0f}",
            f"{vector / raw:.2f}",
            f"{overhead_us:.0f}",
            f"{raw / vector - 1.0:.0%}",
        ]


HEADER = [
    "env",
    "raw env steps/s",
    "x simple_tag",
    "vector env steps/s",
    "vector SB3 timesteps/s",
    "vector/raw",
    "factory us/env step",
    "vector overhead",
]


def growth(args: argparse.Namespace) -> None:
    """The herding step for ``GROWTH_CATTLE`` x ``GROWTH_ROBOTS``, round robin with ``simple_tag_v4``."""
    reference = Bench("mpe2 simple_tag_v4", simple_tag_v4.parallel_env, {"max_cycles": args.max_cycles})
    grid = {
        (m, n): Bench(
            f"{m}x{n}", functools.partial(make_parallel_env, "herding"), {"n_robots": m, "n_cattle": n}
        )
        for m in GROWTH_ROBOTS
        for n in GROWTH_CATTLE
    }
    for seed in range(args.repeats):
        time_raw_interleaved([reference, *grid.values()], args, seed)
    tag_us = 1e6 / statistics.median(reference.raw)
    print(f"steps={args.steps} repeats={args.repeats}; simple_tag_v4 raw: {tag_us:.0f} us/step\n")
    print("| robots | " + " | ".join(f"{n} cattle" for n in GROWTH_CATTLE) + f" | {GROWTH_CATTLE[-1]} / 20 |")
    print("| --- " * (len(GROWTH_CATTLE) + 2) + "|")
    for m in GROWTH_ROBOTS:
        us = [1e6 / statistics.median(grid[m, n].raw) for n in GROWTH_CATTLE]
        cells = [f"{u:.0f} us ({u / tag_us:.2f} tag)" for u in us]
        print(f"| {m} | " + " | ".join(cells) + f" | {us[-1] / us[0]:.2f}x |")


def same_bits(task: str, kwargs: dict[str, Any], packages: list[str]) -> bool:
    """Whether the envs of every package in ``packages`` (this one, the reference) give the same seeded
    episodes under random and heuristic actions (each package's own policies)."""
    digests = set()
    for package in packages:
        envs, heuristics = (importlib.import_module(f"{package}.envs{tail}") for tail in ("", ".heuristics"))
        env = envs.make_parallel_env(task, **kwargs)
        policies = [seeded_policy(task, name, heuristics) for name in ("random", "heuristic")]
        digests.add(tuple(episode_digest(env, policy, (0, 1)) for policy in policies))
        env.close()
    return len(digests) == 1


def versus(args: argparse.Namespace) -> None:
    """This tree's raw step against ``args.reference``'s, per task at ``zoo_hparams/iddqn.yml``'s env
    kwargs, alternated; prints the speed-up of each repeat and whether the bits are equal."""
    package = import_reference(args.reference).__name__
    reference = importlib.import_module(f"{package}.envs")
    print(f"steps={args.steps} repeats={args.repeats} chunk={args.chunk}; reference {args.reference}\n")
    print("| task | env kwargs | speed-up per repeat | median [min, max] | same bits |")
    print("| --- | --- | --- | --- | --- |")
    for task in TASKS:
        kwargs = load_entry("iddqn", env_id_of(task)).env_kwargs
        ours = Bench(task, functools.partial(make_parallel_env, task), kwargs)
        theirs = Bench(task, functools.partial(reference.make_parallel_env, task), kwargs)
        equal = same_bits(task, kwargs, ["sb3_ranch", package])  # also loads both trees' kernels
        for seed in range(args.repeats):
            time_raw_interleaved([theirs, ours], args, seed)
        ratios = [new / old for new, old in zip(ours.raw, theirs.raw, strict=True)]
        cells = [
            task,
            ", ".join(f"{k}={v}" for k, v in kwargs.items()),
            " / ".join(f"{r:.2f}" for r in ratios),
            f"**{statistics.median(ratios):.2f}x** [{min(ratios):.2f}, {max(ratios):.2f}]",
            "yes" if equal else "NO",
        ]
        print("| " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=3000, help="env steps per timed run")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per figure (median reported)")
    parser.add_argument("--chunk", type=int, default=200, help="raw steps per env and turn")
    parser.add_argument("--n-envs", type=int, default=4, help="env copies in the vector factory")
    parser.add_argument("--n-cattle", type=int, default=20, help="herd size of the ranch tasks")
    parser.add_argument("--max-cycles", type=int, default=500, help="episode length of every env")
    parser.add_argument("--tuned", action="store_true", help="ranch tasks with the zoo_hparams env settings")
    parser.add_argument("--growth", action="store_true", help="herding growth table (cattle x robots)")
    parser.add_argument(
        "--reference", help="another checkout: its raw step against this tree's (zoo settings)"
    )
    args = parser.parse_args()
    if args.chunk < 1 or args.steps < 1:
        parser.error("--chunk and --steps must be >= 1")
    torch.set_num_threads(1)
    if args.growth:
        growth(args)
        return
    if args.reference:
        versus(args)
        return
    mpe = {"max_cycles": args.max_cycles}
    benches = [
        Bench("mpe2 simple_tag_v4", simple_tag_v4.parallel_env, mpe),
        Bench("mpe2 simple_spread_v4", simple_spread_v4.parallel_env, mpe, vector=[]),
    ]
    ranch = {"n_cattle": args.n_cattle, **mpe}
    benches += [
        Bench(
            task,
            functools.partial(make_parallel_env, task),
            {**ranch, **(TUNED[task] if args.tuned else {})},
            vector=[],
        )
        for task in TASKS
    ]
    for seed in range(args.repeats):  # round robin: a load change on the machine hits every env alike
        time_raw_interleaved(benches, args, seed)
        for bench in benches:
            bench.time_vector(args, seed)

    print(f"steps={args.steps} repeats={args.repeats} n_envs={args.n_envs} n_cattle={args.n_cattle} ", end="")
    print(f"max_cycles={args.max_cycles} tuned={args.tuned}\n")
    reference = statistics.median(benches[0].raw)
    for cells in [HEADER, ["---"] * len(HEADER), *(bench.cells(reference) for bench in benches)]:
        print("| " + " | ".join(cells) + " |")
    slow = [bench.name for bench in benches[2:] if statistics.median(bench.raw) < TARGET_RATIO * reference]
    verdict = "met by every task" if not slow else f"NOT met by {', '.join(slow)}"
    print(f"\ntarget raw >= {TARGET_RATIO:.0f}x simple_tag_v4: {verdict}")
    print(
        "vector columns: timed apart from the raw runs, on other trajectories, so their ratio to raw also\n"
        "carries the machine's drift between the runs; the vector path's own cost (target <= 10 %) is\n"
        "measured on the same steps by benchmarks/bench_vector.py"
    )


if __name__ == "__main__":
    main()
