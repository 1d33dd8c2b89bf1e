"""The floor of a default training run: its irreducible parts timed in one process, beside the run itself.

Usage::

    python benchmarks/bench_floor.py [--algo IDDQN] [--tasks patrol interception herding]
                                     [--timesteps 60000] [--seed 11] [--no-profile] [--compile]
                                     [--json RECORD]
    python benchmarks/bench_floor.py --from-json RECORD      # the table of a record, nothing timed

For each task the run ``sb3-ranch train --algo ALGO --task TASK --seed SEED`` builds (its ``zoo_hparams``
hyperparameters and env kwargs) is trained for ``--timesteps`` SB3 timesteps and timed in CPU time of this
process (``time.process_time``, one torch thread). Then the same workload is timed without any layer that a
training run could do without:

- **env**: the raw PettingZoo ``ParallelEnv`` of each game copy (compiled physics and kernels, no
  SuperSuit, no SB3 wrapper) stepped as many control steps as the run's vector env took, under seeded random
  actions, reset when an episode ends;
- **gradient**: a plain torch loop doing the run's number of gradient steps: the same network (``net_arch``,
  ReLU), batch size, Double-DQN target (eq. (7)), Huber loss and Adam (the file's ``optimizer_kwargs``), on
  batches indexed from preallocated tensors;
- **act**: the run's number of batched greedy forward passes (one per vector step, all SB3 envs at once).

The floor is the sum of the three. Printed per task: end-to-end CPU seconds, the floor and its parts, their
ratio, and (unless ``--no-profile``) where the rest goes, from a cProfile of a second run of the same
length: the shares of the profiled time in the raw env step, the vector and monitor layers above it, the
replay buffer's ``add`` and ``sample``, the rest of ``train()`` (the gradient step with SB3's bookkeeping),
``predict`` and the logger. Shares of a profiled run are approximate (cProfile slows Python calls more than
compiled work); the ratio to the floor is measured without the profiler. ``--json`` also writes the figures
with the settings, the machine (CPU, numpy's SIMD level, the load average before and after: a timing means
something only on an otherwise idle machine) and the source commit; ``--from-json`` prints them again.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import platform
import pstats
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.fingerprint import numerics_platform
from sb3_ranch.experiments.script_records import add_record_options, read_record, write_record
from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model, source_commit


@dataclass(frozen=True)
class Workload:
    """The counts a run of ``timesteps`` SB3 timesteps does (SB3's off-policy loop arithmetic)."""

    n_copies: int
    n_sb3_envs: int
    vector_steps: int
    gradient_steps: int
    batch_size: int
    obs_dim: int
    n_actions: int


def workload_of(model: Any, n_copies: int, timesteps: int) -> Workload:
    """SB3 collects ``train_freq`` vector steps, then trains ``gradient_steps`` (past ``learning_starts``)."""
    n_envs = model.n_envs
    vector_steps = -(-timesteps // n_envs)
    frequency = model.train_freq.frequency
    per_rollout = n_envs * frequency
    rollouts = vector_steps // frequency
    trained = sum(1 for i in range(1, rollouts + 1) if i * per_rollout > model.learning_starts)
    return Workload(
        n_copies=n_copies,
        n_sb3_envs=n_envs,
        vector_steps=vector_steps,
        gradient_steps=trained * model.gradient_steps,
        batch_size=model.batch_size,
        obs_dim=int(np.prod(model.observation_space.shape)),
        n_actions=int(model.action_space.n),
    )


def time_raw_env(task: str, env_kwargs: dict[str, Any], work: Workload, seed: int) -> float:
    """CPU seconds of ``work.vector_steps`` control steps of every copy's raw ParallelEnv."""
    envs = [make_parallel_env(task, **env_kwargs) for _ in range(work.n_copies)]
    rng = np.random.default_rng(seed)
    for index, env in enumerate(envs):
        env.reset(seed=seed + index)
    agents = envs[0].possible_agents
    n_actions = envs[0].action_space(agents[0]).n
    actions = rng.integers(n_actions, size=(work.vector_steps, work.n_copies, len(agents)))
    start = time.process_time()
    for step in range(work.vector_steps):
        for index, env in enumerate(envs):
            joint_action = dict(zip(agents, actions[step, index], strict=True))
            _, _, terminations, truncations, _ = env.step(joint_action)
            if any(terminations.values()) or any(truncations.values()):
                env.reset()
    return time.process_time() - start


def q_network(obs_dim: int, net_arch: list[int], n_actions: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for width_in, width_out in zip([obs_dim, *net_arch[:-1]], net_arch, strict=True):
        layers += [nn.Linear(width_in, width_out), nn.ReLU()]
    return nn.Sequential(*layers, nn.Linear(net_arch[-1] if net_arch else obs_dim, n_actions))


def time_gradient_steps(model: Any, work: Workload, seed: int, compiled: bool = False) -> float:
    """CPU seconds of ``work.gradient_steps`` Double-DQN steps in plain torch (eq. (7), Huber, Adam).

    With ``compiled`` the whole step (target, loss, backward, optimizer) is one ``torch.compile`` call; its
    compilation is done by warm-up steps before the clock starts (its CPU cost is printed apart).
    """
    torch.manual_seed(seed)
    net_arch = list(model.policy_kwargs.get("net_arch", [64, 64]))
    online = q_network(work.obs_dim, net_arch, work.n_actions)
    target = q_network(work.obs_dim, net_arch, work.n_actions)
    target.load_state_dict(online.state_dict())
    optimizer_kwargs = dict(model.policy_kwargs.get("optimizer_kwargs", {}))
    optimizer = torch.optim.Adam(online.parameters(), lr=float(model.learning_rate), **optimizer_kwargs)
    rows = max(work.batch_size * 64, 10_000)
    generator = torch.Generator().manual_seed(seed)
    obs = torch.randn(rows, work.obs_dim, generator=generator)
    next_obs = torch.randn(rows, work.obs_dim, generator=generator)
    actions = torch.randint(work.n_actions, (rows, 1), generator=generator)
    rewards = torch.randn(rows, 1, generator=generator)
    dones = (torch.rand(rows, 1, generator=generator) < 0.01).float()
    gamma = float(model.gamma)

    def gradient_step(index: torch.Tensor) -> None:
        with torch.no_grad():
            next_actions = online(next_obs[index]).argmax(dim=1, keepdim=True)  # eq. (7): online picks
            next_q = target(next_obs[index]).gather(1, next_actions)  # the target network evaluates
            target_q = rewards[index] + (1.0 - dones[index]) * gamma * next_q
        current_q = online(obs[index]).gather(1, actions[index])
        loss = F.smooth_l1_loss(current_q, target_q)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    step = torch.compile(gradient_step) if compiled else gradient_step
    if compiled:
        start = time.process_time()
        for _ in range(3):  # compile, then the recompilation-free steady state
            step(torch.randint(rows, (work.batch_size,), generator=generator))
        print(f"  torch.compile of the gradient step: {time.process_time() - start:.1f} CPU s")
    start = time.process_time()
    for _ in range(work.gradient_steps):
        step(torch.randint(rows, (work.batch_size,), generator=generator))
    return time.process_time() - start


def time_action_selection(model: Any, work: Workload, compiled: bool = False) -> float:
    """CPU seconds of ``work.vector_steps`` greedy forward passes over all SB3 envs at once."""
    net = q_network(work.obs_dim, list(model.policy_kwargs.get("net_arch", [64, 64])), work.n_actions)
    batch = torch.randn(work.n_sb3_envs, work.obs_dim)

    def greedy(observations: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            return net(observations).argmax(dim=1)

    act = torch.compile(greedy) if compiled else greedy
    for _ in range(3 if compiled else 0):
        act(batch)
    start = time.process_time()
    for _ in range(work.vector_steps):
        act(batch).numpy()
    return time.process_time() - start


#: (label, file fragment, function): the profile sections, each the largest cumulative time of its entries
#: whose file contains the fragment (vector.py and concat.py are the vector layers, not the raw env)
PROFILE_SECTIONS = (
    ("vector + monitor layers (incl. env)", "vec_env", "step_wait"),
    ("raw env step", "sb3_ranch/envs", "step"),
    ("buffer add", "buffers", "add"),
    ("buffer sample", "buffers", "sample"),
    ("train() (incl. sample)", "", "train"),
    ("predict", "policies", "predict"),
    ("logger", "logger", "dump"),
)
VECTOR_LAYER_FILES = ("vector.py", "concat.py", "joint.py")


def profile_shares(model: Any, timesteps: int) -> dict[str, float]:
    profiler = cProfile.Profile()
    profiler.enable()
    model.learn(total_timesteps=timesteps)
    profiler.disable()
    stats = pstats.Stats(profiler)
    shares = {}
    for label, fragment, function in PROFILE_SECTIONS:
        best = max(
            (
                cumulative
                for (filename, _, name), (_, _, _, cumulative, _) in stats.stats.items()
                if name == function
                and fragment in filename.replace("\\", "/")
                and not filename.endswith(VECTOR_LAYER_FILES if fragment == "sb3_ranch/envs" else ())
            ),
            default=0.0,
        )
        shares[label] = best / stats.total_tt
    return shares


def build(
    algo: str, task: str, seed: int, timesteps: int, hyperparameters: dict[str, Any] | None = None
) -> tuple[Any, dict[str, Any], int]:
    """(model, env kwargs, env copies) of the default run, ``hyperparameters`` overriding the file's."""
    spec = RunSpec(
        algorithm=algo,
        task=task,
        seed=seed,
        n_timesteps=timesteps,
        eval_episodes=0,
        hyperparameters=dict(hyperparameters or {}),
    )
    run = resolve_run(spec)
    model = build_model(run, device="cpu")
    env_kwargs = {key: value for key, value in run.env_kwargs.items() if key != "continuous_actions"}
    return model, env_kwargs, run.entry.n_envs


def warm_up(algo: str, task: str, seed: int) -> None:
    """Load numba's cached kernels and torch's first allocations, so neither is timed below."""
    model, _, _ = build(algo, task, seed, 0)
    model.learn(total_timesteps=int(model.learning_starts) + 64 * model.n_envs)


def _cpu_model() -> str:
    """The CPU's model name (Linux), else the machine type."""
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.exists() else []
    names = [line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")]
    return names[0] if names else platform.machine()


def _load_average() -> float:
    """The 1-minute load average (a record shows whether the machine was otherwise idle)."""
    return os.getloadavg()[0]


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Times every task's run and floor (and the optional parts); prints each table line as it is measured;
    returns the record."""
    settings = {
        "algo": args.algo, "timesteps": args.timesteps, "seed": args.seed, "commit": source_commit(),
        "platform": numerics_platform(), "cpu": _cpu_model(),
        "load_average_start": _load_average(),
    }  # fmt: skip
    record: dict[str, Any] = {"settings": settings, "rows": []}
    print(table_lines(record)[0] + "\n" + table_lines(record)[1], flush=True)
    for task in args.tasks:
        warm_up(args.algo, task, args.seed)
        model, env_kwargs, n_copies = build(args.algo, task, args.seed, args.timesteps)
        start = time.process_time()
        model.learn(total_timesteps=args.timesteps)
        end_to_end = time.process_time() - start
        work = workload_of(model, n_copies, args.timesteps)
        env, gradient, act = (
            time_raw_env(task, env_kwargs, work, args.seed),
            time_gradient_steps(model, work, args.seed),
            time_action_selection(model, work),
        )
        row: dict[str, Any] = {
            "task": task,
            "end_to_end": end_to_end,
            "env": env,
            "gradient": gradient,
            "act": act,
        }
        if args.compile:  # eager / compiled CPU time of the two network parts
            row["compiled_speedup"] = {
                "gradient": gradient / time_gradient_steps(model, work, args.seed, compiled=True),
                "act": act / time_action_selection(model, work, compiled=True),
            }
        if not args.no_profile:
            profiled, _, _ = build(args.algo, task, args.seed, args.timesteps)
            row["profile_shares"] = profile_shares(profiled, args.timesteps)
        record["rows"].append(row)
        print(table_lines(record)[-1], flush=True)
    settings["load_average_end"] = _load_average()
    return record


def table_lines(record: dict[str, Any]) -> list[str]:
    """The table's header, rule and one line per task (CPU seconds of one process)."""
    lines = [
        "| task | end to end | floor | raw env | gradient steps | action selection | end to end / floor |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in record["rows"]:
        floor = row["env"] + row["gradient"] + row["act"]
        parts = " | ".join(f"{row[part]:.1f}" for part in ("env", "gradient", "act"))
        ratio = row["end_to_end"] / floor
        lines.append(f"| {row['task']} | {row['end_to_end']:.1f} | {floor:.1f} | {parts} | {ratio:.2f} |")
    return lines


def table(record: dict[str, Any]) -> str:
    """The record's table, the optional compiled and profile lines, and its provenance line."""
    lines = table_lines(record)
    for row in record["rows"]:
        if "compiled_speedup" in row:
            speedup = row["compiled_speedup"]
            lines.append(
                f"\n{row['task']}, eager / torch.compile CPU time: gradient {speedup['gradient']:.2f}x, "
                f"act {speedup['act']:.2f}x"
            )
        if "profile_shares" in row:
            shares = ", ".join(f"{k} {v:.0%}" for k, v in row["profile_shares"].items())
            lines.append(f"\n{row['task']}, shares of a profiled run: {shares}")
    s = record["settings"]
    load = f"{s['load_average_start']:.1f} -> {s.get('load_average_end', float('nan')):.1f}"
    lines.append(
        f"\nMeasured with: `python benchmarks/bench_floor.py`, {s['algo']}'s default run, {s['timesteps']:,} "
        f"timesteps, seed {s['seed']}, one torch thread; {s['cpu']}, numpy SIMD {s['platform']['simd']}, "
        f"load average {load}; commit {s['commit']}."
    )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="IDDQN", help="comparison row (its zoo_hparams file)")
    parser.add_argument("--tasks", nargs="+", default=["patrol", "interception", "herding"])
    parser.add_argument("--timesteps", type=int, default=60_000, help="SB3 timesteps of the timed run")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--no-profile", action="store_true", help="skip the profiled breakdown run")
    parser.add_argument(
        "--compile", action="store_true", help="also time the gradient and act parts under torch.compile"
    )
    add_record_options(parser, "time nothing")
    args = parser.parse_args()
    if args.from_json is not None:
        print(table(read_record(parser, args, {"settings", "rows"})))
        return
    if args.timesteps < 1:
        parser.error(f"--timesteps must be >= 1, got {args.timesteps}")
    torch.set_num_threads(1)
    record = measure(args)
    print("\n".join(table(record).split("\n")[len(table_lines(record)) :]))
    if args.json is not None:
        write_record(record, args.json)


if __name__ == "__main__":
    main()
