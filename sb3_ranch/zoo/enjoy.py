"""``sb3-ranch zoo enjoy`` for the ranch ids: rl_zoo3's own loop cannot step a parameter-sharing env."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np
import torch
import yaml
from huggingface_sb3 import EnvironmentName
from rl_zoo3.utils import ALGOS, get_model_path

from sb3_ranch.experiments.hparams import ALGO_NAMES
from sb3_ranch.tasks import task_of
from sb3_ranch.zoo.bridge import SafeStoreDict, make_ranch_vec_env
from sb3_ranch.zoo.errors import ZooUsageError, first_line


def _enjoy_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sb3-ranch zoo enjoy",
        description="Run a policy trained by `sb3-ranch zoo train` on a ranch id and print episode "
        "statistics (one episode per robot; render videos with `sb3-ranch record`).",
    )
    parser.add_argument("--env", required=True, help="ranch gymnasium id, e.g. RanchHerding-v0")
    parser.add_argument("--algo", required=True, choices=ALGO_NAMES)
    parser.add_argument("-f", "--folder", default="logs", help="log folder of `zoo train`")
    parser.add_argument("--exp-id", type=int, default=0, help="experiment id (0: latest)")
    parser.add_argument("-n", "--n-timesteps", type=int, default=1000, help="vec-env steps to run")
    parser.add_argument("--n-envs", type=int, default=1, help="games run side by side")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--stochastic", action="store_true", help="sample actions instead of greedy ones")
    parser.add_argument("--deterministic", action="store_true", help="greedy actions (the default)")
    parser.add_argument("--num-threads", type=int, default=-1, help="torch threads (-1: torch's default)")
    parser.add_argument("--load-best", action="store_true")
    parser.add_argument("--load-checkpoint", type=int, help="timesteps of the checkpoint to load")
    parser.add_argument("--load-last-checkpoint", action="store_true")
    parser.add_argument("--no-render", action="store_true", help="accepted for rl_zoo3 compatibility")
    parser.add_argument("--device", default="auto")
    parser.add_argument("--env-kwargs", type=str, nargs="+", action=SafeStoreDict, default={})
    return parser


def enjoy_ranch(argv: Sequence[str]) -> dict[str, float]:
    """rl_zoo3 ``enjoy`` for the ranch ids: greedy rollouts of a saved zoo model on our vec env.

    rl_zoo3's own loop cannot run here: it treats ``dones`` of one game as a scalar, but a ranch game is
    ``n_robots`` SB3 envs. Statistics are per robot-episode (SB3's ``VecMonitor`` semantic).

    :param argv: ``enjoy`` options (see ``--help``)
    :return: ``{"episodes", "mean_reward", "success_rate"}`` (also printed)
    """
    args = _enjoy_parser().parse_args(argv)
    if args.deterministic and args.stochastic:
        raise ZooUsageError("--deterministic and --stochastic exclude each other")
    if args.num_threads > 0:
        torch.set_num_threads(args.num_threads)
    env_name = EnvironmentName(args.env)
    try:  # rl_zoo3 asserts on a missing folder or model
        _, model_path, log_path = get_model_path(
            args.exp_id,
            args.folder,
            args.algo,
            env_name,
            args.load_best,
            args.load_checkpoint,
            args.load_last_checkpoint,
        )
        with open(f"{log_path}/{env_name}/config.yml", encoding="utf-8") as stream:
            env_kwargs = {**(yaml.safe_load(stream).get("env_kwargs") or {}), **args.env_kwargs}
    except (AssertionError, OSError, ValueError) as error:
        raise ZooUsageError(
            f"no trained {args.algo} model for {args.env} in {args.folder!r}: {first_line(error)}"
        ) from error
    env = make_ranch_vec_env(task_of(args.env), args.n_envs, args.seed, env_kwargs)
    model = ALGOS[args.algo].load(model_path, device=args.device)
    rewards, successes = [], []
    obs = env.reset()
    for _ in range(args.n_timesteps):
        action, _ = model.predict(obs, deterministic=not args.stochastic)
        obs, _, dones, infos = env.step(action)
        for info in (infos[i] for i in np.flatnonzero(dones)):
            if "episode" in info:
                rewards.append(float(info["episode"]["r"]))
            if "is_success" in info:
                successes.append(float(info["is_success"]))
    env.close()
    stats = {
        "episodes": float(len(rewards)),
        "mean_reward": float(np.mean(rewards)) if rewards else float("nan"),
        "success_rate": float(np.mean(successes)) if successes else float("nan"),
    }
    print(
        f"{len(rewards)} robot-episodes, mean reward {stats['mean_reward']:.2f}, "
        f"success rate {stats['success_rate']:.3f}"
    )
    return stats
