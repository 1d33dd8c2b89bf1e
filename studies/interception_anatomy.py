"""Which part of interception's coordination decides success: the guard formation or the chase assignment?

    python studies/interception_anatomy.py [[LABEL=]RUN_FOLDER ...] [--json RECORD]
    python studies/interception_anatomy.py --from-json RECORD      # the table of a record, nothing played

Plays, at ``role_hints="none"`` with the tuned files' other env kwargs, 40 held-out episodes (env seeds
7000-7039) of four rules that read only the robot's own observation (``sb3_ranch.envs.scripted``):

- ``Greedy``: chase the nearest loose runaway's interception point, else hold the guard ring's radius;
- ``Claim``: the greedy matching of the team to the loose runaways, the others spread over the guard ring;
- ``Claim chase, Greedy guard``: Claim while a runaway is loose (its matching, the unmatched robots on its
  ring spread), Greedy's guard (hold the ring's radius) while none is;
- ``Greedy chase, Claim guard``: every robot chases its nearest loose runaway, Claim's ring spread otherwise.

Then each trained run given (a ``compare`` / ``train`` run folder holding ``model.zip`` and ``result.json``)
on the same episodes with its own env kwargs. For every policy it prints the success rate and the team's
formation when the first runaway breaks away: the largest angle between two neighbouring robots seen from
the herd centre (120 degrees: evenly spread, 360: one spot) and the robots' mean distance from the herd
centre (the guard ring is 16 m). A run is shown under its ``LABEL`` (default: the folder). ``--json`` also
writes the rows (label, success, gap, distance; for a run its commit, seed and env kwargs) with the source
commit; ``--from-json`` prints the table from such a record (``tests/test_interception_anatomy.py`` checks
that docs/tuning/coordination.md shows the committed record's).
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
from sb3_ranch.envs.scripted import Claim, Greedy
from sb3_ranch.experiments.algorithms import get_algorithm
from sb3_ranch.experiments.evaluation import model_policy
from sb3_ranch.experiments.training import source_commit

EPISODES, FIRST_SEED = 40, 7000


class ClaimChaseGreedyGuard(Claim):
    """Claim while a runaway is loose; with none loose, Greedy's guard (hold the ring's radius)."""

    def _interception(self, e: Any, obs: np.ndarray) -> np.ndarray:
        if self._leads(e, obs).shape[0]:
            return super()._interception(e, obs)
        return Greedy._interception(self, e, obs)  # no runaway loose: Greedy's branch only


class GreedyChaseClaimGuard(Claim):
    """Greedy's chase while a runaway is loose; with none loose, Claim's spread over the guard ring."""

    def _interception(self, e: Any, obs: np.ndarray) -> np.ndarray:
        if self._leads(e, obs).shape[0]:
            return Greedy._interception(self, e, obs)
        return super()._interception(e, obs)


RULES = {
    "Greedy": Greedy,
    "Claim": Claim,
    "Claim chase, Greedy guard": ClaimChaseGreedyGuard,
    "Greedy chase, Claim guard": GreedyChaseClaimGuard,
}


def formation(env: Any) -> tuple[float, float]:
    """The largest angular gap between neighbouring robots around the herd centre (degrees) and their mean
    distance from it (m)."""
    rel = env.pasture.robot_pos - env.herd_centre
    angles = np.sort(np.arctan2(rel[:, 1], rel[:, 0]))
    gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))
    return float(np.degrees(gaps.max())), float(np.hypot(rel[:, 0], rel[:, 1]).mean())


def play(env_kwargs: dict[str, Any], act: Any) -> dict[str, float]:
    """Success rate and the mean formation at the first break-away over the episodes."""
    env = make_parallel_env("interception", **env_kwargs)
    successes, shapes = [], []
    for episode in range(EPISODES):
        observations, _ = env.reset(seed=FIRST_SEED + episode)
        e, shape = env.unwrapped, None
        while env.agents:
            if shape is None and e.loose.any():
                shape = formation(e)
            observations, *_ = env.step(act(env, observations))
        successes.append(e.succeeded)
        shapes.append(shape if shape is not None else (np.nan, np.nan))
    gap, radius = np.nanmean(np.array(shapes), axis=0)
    return {"success": float(np.mean(successes)), "gap_deg": float(gap), "radius_m": float(radius)}


def run_policy(folder: Path) -> tuple[dict[str, Any], Any, dict[str, Any]]:
    """A trained run's env kwargs, greedy policy and provenance (commit, row, seed)."""
    result = json.loads((folder / "result.json").read_text())
    algorithm = get_algorithm(result["spec"]["algorithm"])
    model = algorithm.model_class.load(folder / "model.zip", device="cpu")
    origin = {
        "commit": result["versions"].get("commit"),
        "row": algorithm.name,
        "seed": result["spec"]["seed"],
    }
    return dict(result["env_kwargs"]), model_policy(model), origin


def labelled(argument: str) -> tuple[str, Path]:
    """``FOLDER`` (labelled by itself) if it is one, else ``LABEL=FOLDER`` split at the last ``=`` whose
    right side is a folder (labels may hold ``=``; a folder name too)."""
    if Path(argument).is_dir() or "=" not in argument:
        return argument, Path(argument)
    for at in reversed([i for i, char in enumerate(argument) if char == "="]):
        if Path(argument[at + 1 :]).is_dir():
            return argument[:at], Path(argument[at + 1 :])
    label, _, folder = argument.partition("=")
    return label, Path(folder)  # no such folder: run_policy names it


def table(record: dict[str, Any]) -> str:
    """The Markdown table of a record."""
    lines = [
        "| policy | success | largest gap at the first break-away | mean distance from the herd centre |",
        "|---|---|---|---|",
    ]
    for row in record["rows"]:
        lines.append(
            f"| {row['label']} | {row['success']:.0%} | {row['gap_deg']:.0f} deg | {row['radius_m']:.1f} m |"
        )
    return "\n".join(lines)


def measure(runs: list[str]) -> dict[str, Any]:
    """Plays the rules and the runs; prints each table line as it is measured; returns the record."""
    rule_kwargs = {k: v for k, v in TUNED["interception"].items() if not k.startswith("obs_role_")}
    rule_kwargs["role_hints"] = "none"
    rows = [(name, rule_kwargs, cls("interception").act, {}) for name, cls in RULES.items()]
    for argument in runs:
        label, folder = labelled(argument)
        rows.append((label, *run_policy(folder)))
    record: dict[str, Any] = {
        "episodes": EPISODES,
        "first_seed": FIRST_SEED,
        "commit": source_commit(),
        "rows": [],
    }
    print(table(record))
    for label, kwargs, act, origin in rows:
        record["rows"].append({"label": label, **play(kwargs, act), **origin, "env_kwargs": kwargs})
        print(table({"rows": record["rows"][-1:]}).split("\n")[-1], flush=True)
    return record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*", help="trained run folders (model.zip + result.json), LABEL=FOLDER")
    parser.add_argument("--json", type=Path, help="also write the record here")
    parser.add_argument("--from-json", type=Path, help="print the table of a --json record; play nothing")
    args = parser.parse_args()
    if args.from_json is not None:
        record = json.loads(args.from_json.read_text(encoding="utf-8")) if args.from_json.is_file() else None
        if not isinstance(record, dict) or not isinstance(record.get("rows"), list):
            parser.error(f"--from-json: {args.from_json} is missing or not an anatomy record")
        print(table(record))
        return
    th.set_num_threads(1)
    record = measure(args.runs)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
