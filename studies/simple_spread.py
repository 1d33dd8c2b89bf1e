"""VDN, QMIX and MADDQN on mpe2's ``simple_spread_v4`` (3 agents, defaults, 25 steps), beside scripted
references on the same greedy evaluation episodes.

    python studies/simple_spread.py train --algo QMIX --seed 0 --joint-steps 50000 --out /tmp/simple_spread
    python studies/simple_spread.py scripted --out /tmp/simple_spread
    python studies/simple_spread.py table --out /tmp/simple_spread

``train`` writes ``<out>/<algo>_seed<s>.json``; ``scripted`` writes ``<out>/scripted.json`` (its steering
gain is picked on episodes of seeds 0-49, never the reported ones); ``table`` prints the Markdown table.
The files behind docs/algorithm.md's table are committed in ``results_record/studies/simple_spread/``
(``table --out`` that folder rebuilds it; ``tests/test_simple_spread_scale.py`` checks the page).

Every row is evaluated greedily on the same 100 episodes (env seeds ``EVAL_SEED + i``, never a training
seed). Per episode we keep the mpe2 team return (the sum over the 3 agents of their rewards, summed over
25 steps) and its two parts, so that other MPE versions' reward scales can be computed from the same
episodes: ``distance`` = the sum over steps of ``sum_landmarks min_agents |p_agent - p_landmark|`` and
``collision_pairs`` = the number of (step, agent pair) overlaps. mpe2 with ``local_ratio = 0.5`` gives agent
``i`` the reward ``0.5 * (-distance_t) + 0.5 * (-collisions of i)``, so the team return is
``-1.5 * distance - collision_pairs``; ``to_epymarl_scale`` puts it on the scale of EPyMARL's published MPE
returns (docs/algorithm.md, "Against published Spread returns").

The same budget for every learner: ``--joint-steps`` game steps of 4 copies, one gradient step per vector
step, the same learning rate, discount, exploration schedule, network and soft target update; MADDQN
(parameter sharing, one robot per SB3 env) sees every robot transition as one timestep, so its budget is
``3 x joint steps`` timesteps and its batch ``3 x`` the joint batch (the same robot transitions per
gradient step). The values are untuned (EPyMARL-like: lr 5e-4, gamma 0.99, 64 x 64).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from mpe2 import simple_spread_v4
from scipy.optimize import linear_sum_assignment
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from sb3_ranch.algos import DDQN, QMIX, VDN
from sb3_ranch.envs.joint import make_joint_vec_env
from sb3_ranch.envs.vector import make_vec_env
from sb3_ranch.experiments.training import source_commit

N_AGENTS, MAX_CYCLES, N_ENVS = 3, 25, 4
EVAL_SEED, EVAL_EPISODES, TUNE_EPISODES = 10_000, 100, 50
#: shared by every learner (joint units; MADDQN's are scaled by N_AGENTS in `_maddqn`)
COMMON = {
    "learning_rate": 5e-4,
    "gamma": 0.99,
    "train_freq": 1,
    "gradient_steps": 1,
    "tau": 0.01,
    "exploration_fraction": 0.4,
    "exploration_final_eps": 0.05,
    "max_grad_norm": 10,
}
JOINT = {"buffer_size": 50_000, "batch_size": 32, "learning_starts": 1000, "target_update_interval": N_ENVS}

Policy = Callable[[dict[str, np.ndarray], Any], dict[str, int]]


def make_env() -> Any:
    return simple_spread_v4.parallel_env(N=N_AGENTS, max_cycles=MAX_CYCLES)


# ----------------------------------------------------------------------------- evaluation
def episode_parts(env: Any) -> tuple[float, int]:
    """This step's landmark distance term and collision pairs, from the env's world."""
    world = env.unwrapped.world
    agents = np.array([a.state.p_pos for a in world.agents])
    landmarks = np.array([lm.state.p_pos for lm in world.landmarks])
    distance = np.linalg.norm(agents[:, None] - landmarks[None], axis=2).min(axis=0).sum()
    gaps = np.linalg.norm(agents[:, None] - agents[None], axis=2)
    sizes = np.array([a.size for a in world.agents])
    touching = gaps < sizes[:, None] + sizes[None]
    return float(distance), int(np.triu(touching, k=1).sum())


def evaluate(policy: Policy, seeds: range) -> dict[str, list[float]]:
    """Team return, distance and collision pairs of one episode per seed."""
    env = make_env()
    out: dict[str, list[float]] = {"team_return": [], "distance": [], "collision_pairs": []}
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        team_return, distance, pairs = 0.0, 0.0, 0
        while env.agents:
            obs, rewards, _, _, _ = env.step(policy(obs, rng))
            team_return += float(sum(rewards.values()))
            step_distance, step_pairs = episode_parts(env)
            distance, pairs = distance + step_distance, pairs + step_pairs
        out["team_return"].append(team_return)
        out["distance"].append(distance)
        out["collision_pairs"].append(pairs)
    env.close()
    return out


def model_policy(model: Any) -> Policy:
    def act(obs: dict[str, np.ndarray], rng: Any) -> dict[str, int]:
        agents = list(obs)
        actions, _ = model.predict(np.stack([obs[a] for a in agents]), deterministic=True)
        return {agent: int(action) for agent, action in zip(agents, actions, strict=True)}

    return act


# ----------------------------------------------------------------------------- scripted references
def steer(relative: np.ndarray, velocity: np.ndarray, damping_gain: float) -> int:
    """The discrete action (0 none, 1 -x, 2 +x, 3 -y, 4 +y) along the larger axis of
    ``relative - damping_gain * velocity`` (a PD rule on the target offset); none when it is small."""
    command = relative - damping_gain * velocity
    if np.abs(command).max() < 0.02:
        return 0
    axis = int(np.argmax(np.abs(command)))
    return 1 + 2 * axis + int(command[axis] > 0)


def _landmarks(observation: np.ndarray) -> np.ndarray:
    """The landmarks' positions relative to the agent (obs layout: vel 2, pos 2, landmarks 2 N, ...)."""
    return observation[4 : 4 + 2 * N_AGENTS].reshape(N_AGENTS, 2)


def nearest_policy(damping_gain: float) -> Policy:
    def act(obs: dict[str, np.ndarray], rng: Any) -> dict[str, int]:
        actions = {}
        for agent, o in obs.items():
            relative = _landmarks(o)
            target = relative[np.argmin(np.linalg.norm(relative, axis=1))]
            actions[agent] = steer(target, o[:2], damping_gain)
        return actions

    return act


def assignment_policy(damping_gain: float) -> Policy:
    """Each step, the joint agent-to-landmark assignment of least total distance (Hungarian method)."""

    def act(obs: dict[str, np.ndarray], rng: Any) -> dict[str, int]:
        agents = list(obs)
        relative = np.stack([_landmarks(obs[a]) for a in agents])
        rows, cols = linear_sum_assignment(np.linalg.norm(relative, axis=2))
        return {
            agents[r]: steer(relative[r, c], obs[agents[r]][:2], damping_gain)
            for r, c in zip(rows, cols, strict=True)
        }

    return act


def random_policy(obs: dict[str, np.ndarray], rng: Any) -> dict[str, int]:
    return {agent: int(rng.integers(5)) for agent in obs}


def scripted(out: Path) -> None:
    """Tune the steering gain on seeds 0-49, report every reference on the evaluation seeds."""
    tune, report = range(TUNE_EPISODES), range(EVAL_SEED, EVAL_SEED + EVAL_EPISODES)
    rows: dict[str, Any] = {"random": evaluate(random_policy, report)}
    for name, factory in (("nearest", nearest_policy), ("assignment", assignment_policy)):
        gains = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
        scores = [np.mean(evaluate(factory(gain), tune)["team_return"]) for gain in gains]
        gain = gains[int(np.argmax(scores))]
        rows[name] = {**evaluate(factory(gain), report), "damping_gain": gain}
    (out / "scripted.json").write_text(json.dumps({"rows": rows, "commit": source_commit()}, indent=1))


# ----------------------------------------------------------------------------- training
def _scaled_rewards(env: VecEnv, scale_rewards: bool) -> VecEnv:
    """SB3's ``VecNormalize`` dividing the rewards by the running std of the discounted return (observations
    untouched), a counterpart of EPyMARL's ``standardise_rewards``; off unless ``--scale-rewards``."""
    return (
        VecNormalize(env, norm_obs=False, norm_reward=True, gamma=COMMON["gamma"]) if scale_rewards else env
    )


def _maddqn(seed: int, joint_steps: int, scale_rewards: bool) -> tuple[Any, int]:
    env = make_vec_env(
        simple_spread_v4.parallel_env, n_envs=N_ENVS, seed=seed, N=N_AGENTS, max_cycles=MAX_CYCLES
    )
    env = _scaled_rewards(env, scale_rewards)
    robot = {key: value * N_AGENTS for key, value in JOINT.items()}
    model = DDQN("MlpPolicy", env, seed=seed, policy_kwargs={"net_arch": [64, 64]}, **COMMON, **robot)
    return model, joint_steps * N_AGENTS


def _joint(algo: type, seed: int, joint_steps: int, scale_rewards: bool) -> tuple[Any, int]:
    env = make_joint_vec_env(
        simple_spread_v4.parallel_env, n_envs=N_ENVS, seed=seed, N=N_AGENTS, max_cycles=MAX_CYCLES
    )
    env = _scaled_rewards(env, scale_rewards)
    kwargs = {"net_arch": [64, 64], "agent_id": True}
    return algo("MultiInputPolicy", env, seed=seed, policy_kwargs=kwargs, **COMMON, **JOINT), joint_steps


def train(algo: str, seed: int, joint_steps: int, out: Path, scale_rewards: bool = False) -> None:
    th.set_num_threads(1)
    model, timesteps = (
        _maddqn(seed, joint_steps, scale_rewards)
        if algo == "MADDQN"
        else _joint({"VDN": VDN, "QMIX": QMIX}[algo], seed, joint_steps, scale_rewards)
    )
    row = algo + ("+scaled" if scale_rewards else "")
    started = time.process_time()
    model.learn(timesteps)
    cpu = time.process_time() - started
    result = evaluate(model_policy(model), range(EVAL_SEED, EVAL_SEED + EVAL_EPISODES))
    record = {
        "algo": row,
        "seed": seed,
        "joint_steps": joint_steps,
        "cpu_seconds": cpu,
        "commit": source_commit(),
        **result,
    }
    (out / f"{row}_seed{seed}.json").write_text(json.dumps(record, indent=1))
    print(row, seed, f"team return {np.mean(result['team_return']):.1f}", f"cpu {cpu:.0f} s")


# ----------------------------------------------------------------------------- table
def table(out: Path) -> str:
    """The Markdown table of the run and scripted files in ``out`` (each learner row: mean +- std over seeds
    of the per-seed means)."""
    rows = [json.loads(p.read_text()) for p in sorted(out.glob("*_seed*.json"))]
    scripted_rows = json.loads((out / "scripted.json").read_text())["rows"]
    lines = [
        "| row | seeds | joint steps | team return | per agent | distance / step | collision pairs / ep "
        "| EPyMARL scale |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for algo in ("VDN", "QMIX", "MADDQN", "VDN+scaled", "QMIX+scaled", "MADDQN+scaled"):
        runs = [r for r in rows if r["algo"] == algo]
        if runs:
            seed_means = {
                k: [np.mean(r[k]) for r in runs] for k in ("team_return", "distance", "collision_pairs")
            }
            lines.append(_row(algo, f"{len(runs)}", f"{runs[0]['joint_steps']}", seed_means, spread=True))
    for name, result in scripted_rows.items():
        means = {k: [np.mean(result[k])] for k in ("team_return", "distance", "collision_pairs")}
        lines.append(_row(name, "-", "-", means))
    return "\n".join(lines)


def _row(name: str, seeds: str, steps: str, means: dict[str, list[float]], spread: bool = False) -> str:
    def cell(values: list[float], scale: float = 1.0, digits: int = 1) -> str:
        text = f"{np.mean(values) * scale:.{digits}f}"
        return text + (f" +- {np.std(values) * scale:.{digits}f}" if spread and len(values) > 1 else "")

    returns = means["team_return"]
    return (
        f"| {name} | {seeds} | {steps} | {cell(returns)} | {cell(returns, 1 / N_AGENTS)} | "
        f"{cell(means['distance'], 1 / MAX_CYCLES, 2)} | {cell(means['collision_pairs'])} | "
        f"{cell([to_epymarl_scale(r) for r in returns])} |"
    )


def _check_episode_shape(n_agents: int, episode_steps: int) -> None:
    if n_agents < 1:
        raise ValueError(f"n_agents must be >= 1, got {n_agents}")
    if episode_steps < 1:
        raise ValueError(f"episode_steps must be >= 1, got {episode_steps}")


def to_epymarl_scale(team_return: float, n_agents: int = N_AGENTS, episode_steps: int = MAX_CYCLES) -> float:
    """An mpe2 ``simple_spread`` team return (``local_ratio = 0.5``) on the scale of EPyMARL's published MPE
    returns: the original MPE's shared reward of one agent, summed over the episode.

    With ``d_t`` the sum over landmarks of the nearest agent's distance, ``c_it`` the other agents
    overlapping agent ``i``, ``D = sum_t d_t`` and ``P = sum_t sum_i c_it / 2`` the overlapping pairs:
    mpe2 gives ``0.5 (-d_t) + 0.5 (-c_it)``, so ``T = -(N / 2) D - P``. The original MPE
    (openai/multiagent-particle-envs, ``simple_spread.py``) gives ``-d_t - 1 - c_it`` (an agent overlaps
    itself) and every agent receives the sum over agents (``shared_reward``); EPyMARL sums the agents'
    rewards and its paper divides that by ``N``, which leaves one agent's shared reward:
    ``E = -N D - N L - 2 P = 2 T - N L``. The on-policy codebase's ``average_episode_rewards`` (MAPPO) is
    the same sum on its own scenario.

    :param team_return: ``T``, the mpe2 team return of one episode (sum over agents and steps)
    :param n_agents: ``N``, the number of agents (and landmarks)
    :param episode_steps: ``L``, the steps of the episode
    :return: ``E = 2 T - N L``
    """
    _check_episode_shape(n_agents, episode_steps)
    return 2.0 * team_return - n_agents * episode_steps


def from_epymarl_scale(
    epymarl_return: float, n_agents: int = N_AGENTS, episode_steps: int = MAX_CYCLES
) -> float:
    """The inverse of ``to_epymarl_scale``: a return on EPyMARL's MPE scale as the mpe2 team return
    ``T = (E + N L) / 2`` of an episode with the same distances and overlaps.

    :param epymarl_return: ``E``, one agent's original-MPE shared reward summed over the episode
    :param n_agents: ``N``, the number of agents (and landmarks)
    :param episode_steps: ``L``, the steps of the episode
    :return: ``T``
    """
    _check_episode_shape(n_agents, episode_steps)
    return (epymarl_return + n_agents * episode_steps) / 2.0


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("command", choices=("train", "scripted", "table"))
    parser.add_argument("--algo", choices=("VDN", "QMIX", "MADDQN"), default="QMIX")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--joint-steps", type=int, default=50_000)
    parser.add_argument("--out", type=Path, default=Path("/tmp/simple_spread"))
    parser.add_argument("--scale-rewards", action="store_true", help="train on VecNormalize-scaled rewards")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.command == "train":
        train(args.algo, args.seed, args.joint_steps, args.out, args.scale_rewards)
    elif args.command == "scripted":
        scripted(args.out)
    else:
        print(table(args.out))


if __name__ == "__main__":
    main()
