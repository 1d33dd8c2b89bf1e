"""Can the learners' network read a scripted rule's actions off the entity observation?

    python studies/clone_probe.py patrol greedy 6000
    python studies/clone_probe.py interception claim 6000 --json results_record/studies/clone_probe.json
    python studies/clone_probe.py --from-json results_record/studies/clone_probe.json   # the table only

Plays the rule (``greedy`` or ``claim``, :mod:`sb3_ranch.envs.scripted`) for 60 episodes (env seeds
5000-5059) at ``role_hints="local"``, with the tuned files' other env kwargs, and records every robot's
(observation, action). The ``local`` observation holds every ``none`` block plus the ``*_local`` features,
so the same samples give both levels. It then fits the learners' 64 x 64 ReLU MLP (Adam, lr 5e-4, batch 128,
cross-entropy over the 9 actions) for the given number of gradient steps, once on the ``none`` columns and
once on the whole ``local`` vector, and prints the accuracy on the held-out 20 % of the samples at a tenth,
a third and all of the steps. A rule the network cannot fit from ``none`` would make ``none`` a test of
capacity; one it fits says the learners' gap is in the reward signal, not the representation.

``--json`` adds (or replaces) the probe's line in a record (task, rule, samples, steps, the final held-out
accuracies, the source commit); ``--from-json`` prints the table of docs/tuning/coordination.md from it
(``tests/test_clone_probe.py`` checks that the page shows the committed record's).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from sb3_ranch.envs import make_parallel_env
from sb3_ranch.envs.fingerprint import TUNED
from sb3_ranch.envs.scripted import make_controller
from sb3_ranch.experiments.training import source_commit

EPISODES, FIRST_SEED, N_ACTIONS = 60, 5000, 9


def play(task: str, rule: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rule's (observations, actions) at ``local`` and the column indices of the ``none`` blocks."""
    kwargs = {key: value for key, value in TUNED[task].items() if not key.startswith("obs_role_")}
    env = make_parallel_env(task, **kwargs, role_hints="local")
    controller = make_controller(rule, task)
    observations, actions = [], []
    for episode in range(EPISODES):
        obs, _ = env.reset(seed=FIRST_SEED + episode)
        while env.agents:
            act = controller.act(env, obs)
            for agent in obs:
                observations.append(obs[agent])
                actions.append(int(act[agent]))
            obs, *_ = env.step(act)
    layout = env.unwrapped.obs_layout
    columns = np.arange(len(observations[0]))
    none_columns = np.concatenate(
        [columns[layout.columns(b.name)] for b in layout.blocks if not b.name.endswith("_local")]
    )
    env.close()
    return np.asarray(observations, dtype=np.float32), np.asarray(actions), none_columns


def fit(x: np.ndarray, y: np.ndarray, steps: int) -> list[tuple[int, float]]:
    """Held-out accuracy of the 64 x 64 MLP at a tenth, a third and all of ``steps`` (seeded split)."""
    generator = th.Generator().manual_seed(0)
    th.manual_seed(0)
    order = th.randperm(len(x), generator=generator)
    train, test = order[: int(0.8 * len(x))], order[int(0.8 * len(x)) :]
    inputs, labels = th.as_tensor(x), th.as_tensor(y)
    layers = [th.nn.Linear(x.shape[1], 64), th.nn.ReLU(), th.nn.Linear(64, 64), th.nn.ReLU()]
    net = th.nn.Sequential(*layers, th.nn.Linear(64, N_ACTIONS))
    optimizer = th.optim.Adam(net.parameters(), lr=5e-4)
    checkpoints, scores = {steps // 10, steps // 3, steps}, []
    for step in range(1, steps + 1):
        batch = train[th.randint(len(train), (128,), generator=generator)]
        loss = th.nn.functional.cross_entropy(net(inputs[batch]), labels[batch])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if step in checkpoints:
            with th.no_grad():
                scores.append((step, float((net(inputs[test]).argmax(1) == labels[test]).float().mean())))
    return scores


def table(record: list[dict[str, Any]]) -> str:
    """The Markdown table of a record: one line per probe, the final held-out accuracies."""
    lines = ["| task | rule | samples | from `none` | from `local` |", "|---|---|---|---|---|"]
    for probe in record:
        accuracies = f"{100 * probe['none']:.0f} % | {100 * probe['local']:.0f} %"
        lines.append(
            f"| {probe['task']} | {probe['rule'].capitalize()} | {probe['samples']:,} | {accuracies} |"
        )
    return "\n".join(lines)


def add_to_record(path: Path, probe: dict[str, Any]) -> None:
    """Write ``probe`` into the record at ``path``, replacing an earlier line of the same task and rule."""
    record = json.loads(path.read_text(encoding="utf-8")) if path.exists() else []
    record = [p for p in record if (p["task"], p["rule"]) != (probe["task"], probe["rule"])] + [probe]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(sorted(record, key=lambda p: (p["task"], p["rule"])), indent=1) + "\n")


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("task", nargs="?", choices=sorted(TUNED))
    parser.add_argument("rule", nargs="?", choices=("greedy", "claim"))
    parser.add_argument("steps", type=int, nargs="?", default=6000, help="gradient steps (default 6000)")
    parser.add_argument("--json", type=Path, help="add the probe's line to this record")
    parser.add_argument("--from-json", type=Path, help="print the table of a record; probe nothing")
    args = parser.parse_args()
    if args.from_json is not None:
        if args.task is not None:
            parser.error("--from-json prints a record's table: give no TASK or RULE with it")
        record = json.loads(args.from_json.read_text(encoding="utf-8")) if args.from_json.is_file() else None
        if not isinstance(record, list) or not all(isinstance(p, dict) and "task" in p for p in record):
            parser.error(f"--from-json: {args.from_json} is missing or not a clone-probe record")
        print(table(record))
        return
    if args.task is None or args.rule is None:
        parser.error("give TASK and RULE (or --from-json RECORD)")
    if args.steps < 1:
        parser.error(f"steps must be >= 1, got {args.steps}")
    th.set_num_threads(1)
    x, y, none_columns = play(args.task, args.rule)
    print(f"{args.task} {args.rule}: {len(x)} samples, {x.shape[1]} local / {len(none_columns)} none columns")
    from_none, from_local = fit(x[:, none_columns], y, args.steps), fit(x, y, args.steps)
    print("  from none :", from_none)
    print("  from local:", from_local)
    if args.json is not None:
        probe = {
            "task": args.task, "rule": args.rule, "samples": len(x), "steps": args.steps,
            "none": from_none[-1][1], "local": from_local[-1][1], "commit": source_commit(),
        }  # fmt: skip
        add_to_record(args.json, probe)


if __name__ == "__main__":
    main()
