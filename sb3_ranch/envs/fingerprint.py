"""Reproducibility fingerprints: SHA-256 over seeded episodes of the ranch envs and of the vector path.

A fingerprint hashes everything a learner can see: every observation (the float32 bytes), reward (float64
bytes), termination, truncation and info (``json`` with sorted keys; floats as ``repr``, which is exact), of
seeded episodes under seeded random and scripted (heuristic) actions. Two versions of the env code that give
the same fingerprint produce bit-identical transitions. ``benchmarks/env_fingerprint.py`` prints them and
compares them with the recorded ones (``benchmarks/env_fingerprint.json``), so a speed-up of the env step can
prove that it changed no result.

Settings (:data:`SETTINGS`): ``paper`` is the paper-literal env (defaults: one decision per 0.2 s control
step, eqs. (8)-(10) rewards), ``paper-continuous`` the same with ``Box`` actions, ``tuned`` the learnable
settings of ``zoo_hparams`` (shaped reward, decision interval 5 / 10, agent id and role target in the
observation), ``large-herd`` the paper-literal env with 200 animals and 5 robots.

The bits also depend on the machine: besides the versions of numpy, pymunk and numba, numpy's SIMD level
(:func:`simd_level`) picks the loops of ``exp``, ``log``, ``cos``, ``tanh`` and ``arctan2``, whose last bits
differ between an AVX2 and an AVX-512 machine, so records of bits are kept per :func:`numerics_platform`.
"""

from __future__ import annotations

import hashlib
import json
import platform
from collections.abc import Callable
from types import ModuleType
from typing import Any

import numba
import numpy as np
import pymunk

from sb3_ranch.envs import TASKS, make_parallel_env
from sb3_ranch.envs import heuristics as own_heuristics
from sb3_ranch.envs.vector import make_vec_env

__all__ = [
    "SETTINGS",
    "episode_digest",
    "episode_fingerprints",
    "numerics_platform",
    "seeded_policy",
    "simd_level",
    "vector_fingerprint",
]
#: numpy's x86 SIMD levels, lowest first (numpy 2.4's names of its dispatch groups)
X86_LEVELS = ("X86_V2", "X86_V3", "X86_V4")

_TUNED_COMMON = {"obs_agent_id": True, "obs_role_target": True, "reward_mode": "shaped"}
# the learnable settings of zoo_hparams/iddqn.yml (and ddqn.yml) per task at the hinted level `target`
# (decision interval, agent id, shaped reward); the files themselves set each task's level (`role_hints`)
TUNED = {
    "patrol": {**_TUNED_COMMON, "decision_interval": 5, "shaping_gamma": 0.95},
    "interception": {**_TUNED_COMMON, "decision_interval": 5, "shaping_gamma": 0.95},
    "herding": {**_TUNED_COMMON, "decision_interval": 10, "shaping_gamma": 0.97},
}
SETTINGS: dict[str, dict[str, dict[str, Any]]] = {
    "paper": {task: {} for task in TASKS},
    "paper-continuous": {task: {"continuous_actions": True} for task in TASKS},
    "tuned": TUNED,
    "large-herd": {task: {"n_cattle": 200, "n_robots": 5} for task in TASKS},
}


def simd_level() -> str:
    """The highest of numpy's x86 SIMD levels (:data:`X86_LEVELS`) this machine runs (X86_V4: AVX-512;
    X86_V3: AVX2 and FMA), or ``platform.machine()`` where numpy reports none (other CPUs)."""
    try:
        from numpy._core._multiarray_umath import __cpu_baseline__, __cpu_features__
    except ImportError:  # numpy's private module moved: name the machine instead
        return platform.machine()
    found = [name for name in X86_LEVELS if __cpu_features__.get(name) or name in __cpu_baseline__]
    return found[-1] if found else platform.machine()


def numerics_platform() -> dict[str, str]:
    """What seeded floating-point results depend on besides this package: the versions of numpy, pymunk
    and numba, and numpy's SIMD level (:func:`simd_level`). A record of bits holds on a matching platform."""
    return {
        "numpy": np.__version__,
        "pymunk": pymunk.version,
        "numba": numba.__version__,
        "simd": simd_level(),
    }


def _canonical(value: Any) -> Any:
    """JSON-ready copy of an info value: arrays as (dtype, shape, hex bytes), numpy scalars as Python."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, np.ndarray):
        return [str(value.dtype), list(value.shape), value.tobytes().hex()]
    if isinstance(value, np.generic):
        return _canonical(value.item())
    if isinstance(value, float):
        return repr(value)  # exact: repr round-trips every float64
    return value


def _update(digest: Any, *parts: Any) -> None:
    digest.update(json.dumps(_canonical(list(parts)), sort_keys=True).encode())


def episode_fingerprints(
    setting: str, policies: tuple[str, ...] = ("random", "heuristic"), seeds: tuple[int, ...] = (0, 1, 2)
) -> dict[str, str]:
    """SHA-256 of seeded ``ParallelEnv`` episodes, one per task and policy of ``setting``.

    :param setting: a key of :data:`SETTINGS`
    :param policies: ``"random"`` (``RandomPolicy(seed + 1000)``) and/or ``"heuristic"``
    :param seeds: one full episode per seed, ``reset(seed=seed)``
    :return: ``{"<task>/<policy>": hex digest}``
    """
    out = {}
    for task, kwargs in SETTINGS[setting].items():
        for policy_name in policies:
            env = make_parallel_env(task, **kwargs)
            out[f"{task}/{policy_name}"] = episode_digest(env, seeded_policy(task, policy_name), seeds)
            env.close()
    return out


def seeded_policy(task: str, policy_name: str, heuristics: ModuleType | None = None) -> Callable[[int], Any]:
    """The policy of a fingerprint episode by its seed: ``"random"`` is ``RandomPolicy(seed + 1000)``,
    ``"heuristic"`` the task's scripted controller.

    :param heuristics: the module holding ``RandomPolicy`` and ``make_heuristic`` (default this package's
        :mod:`sb3_ranch.envs.heuristics`; another checkout's for its envs)
    """
    module = heuristics or own_heuristics
    if policy_name == "random":
        return lambda seed: module.RandomPolicy(seed + 1000)
    return lambda seed: module.make_heuristic(task)


def episode_digest(env: Any, policy: Callable[[int], Any], seeds: tuple[int, ...]) -> str:
    """SHA-256 of one seeded episode per seed of the ranch ``ParallelEnv`` ``env``.

    :param policy: the acting policy by episode seed (:func:`seeded_policy`)
    :param seeds: one full episode per seed, ``reset(seed=seed)``
    :return: the hex digest
    """
    digest = hashlib.sha256()
    for seed in seeds:
        actor = policy(seed)
        observations, infos = env.reset(seed=seed)
        _update(digest, observations, infos)
        while env.agents:
            step = env.step(actor.act(env, observations))
            observations = step[0]
            _update(digest, *step)
    return digest.hexdigest()


def vector_fingerprint(setting: str, n_envs: int = 2, n_steps: int = 400, seed: int = 0) -> dict[str, str]:
    """SHA-256 of ``make_vec_env(task, n_envs, seed)`` under seeded random actions, per task of ``setting``:
    observations, rewards, dones and infos (incl. ``terminal_observation``) of every vector step.

    :return: ``{"<task>/vector": hex digest}``
    """
    out = {}
    for task, kwargs in SETTINGS[setting].items():
        vec_env = make_vec_env(task, n_envs=n_envs, seed=seed, monitor=False, **kwargs)
        rng, digest = np.random.default_rng(seed + 2000), hashlib.sha256()
        _update(digest, vec_env.reset())
        space = vec_env.action_space
        for _ in range(n_steps):
            if kwargs.get("continuous_actions"):
                actions = rng.uniform(-1.0, 1.0, (vec_env.num_envs, *space.shape)).astype(np.float32)
            else:
                actions = rng.integers(space.n, size=vec_env.num_envs)
            _update(digest, *vec_env.step(actions))
        vec_env.close()
        out[f"{task}/vector"] = digest.hexdigest()
    return out
