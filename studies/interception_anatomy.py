"""Which part of interception's coordination decides success: the guard formation or the chase assignment?

    python studies/interception_anatomy.py [RUN_FOLDER ...]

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
centre (the guard ring is 16 m).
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


def run_policy(folder: Path) -> tuple[dict[str, Any], Any]:
    """A trained run's env kwargs and greedy policy."""
    result = json.loads((folder / "result.json").read_text())
    algorithm = get_algorithm(result["spec"]["algorithm"])
    model = algorithm.model_class.load(folder / "model.zip", device="cpu")
    return dict(result["env_kwargs"]), model_policy(model)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*", type=Path, help="trained run folders (model.zip + result.json)")
    args = parser.parse_args()
    th.set_num_threads(1)
    rule_kwargs = {k: v for k, v in TUNED["interception"].items() if not k.startswith("obs_role_")}
    rule_kwargs["role_hints"] = "none"
    print("| policy | success | largest gap at the first break-away | mean distance from the herd centre |")
    print("|---|---|---|---|")
    rows = [(name, rule_kwargs, cls("interception").act) for name, cls in RULES.items()]
    rows += [(str(folder), *run_policy(folder)) for folder in args.runs]
    for name, kwargs, act in rows:
        out = play(kwargs, act)
        print(f"| {name} | {out['success']:.0%} | {out['gap_deg']:.0f} deg | {out['radius_m']:.1f} m |")


if __name__ == "__main__":
    main()
