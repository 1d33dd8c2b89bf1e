"""Ranch environments: patrol, livestock interception and herding as native PettingZoo ParallelEnvs.

``patrol_v0``, ``interception_v0`` and ``herding_v0`` expose ``env`` (AEC), ``parallel_env`` and ``raw_env``
like mpe2's modules; ``make_parallel_env(task, **kwargs)`` builds one by task name, and ``make_vec_env``
(SuperSuit parameter sharing, ``sb3_ranch.envs.vector``) gives an SB3 ``VecEnv``. Modules are imported
lazily (PEP 562), so importing this package is cheap.

The envs are also in PettingZoo's registry (PettingZoo >= 1.27), in both the ``"parallel"`` and the
``"aec"`` registry under ``sb3_ranch/patrol_v0``, ``sb3_ranch/interception_v0``, ``sb3_ranch/herding_v0``::

    import pettingzoo, sb3_ranch.envs
    env = pettingzoo.make("parallel", "sb3_ranch/herding_v0", n_robots=3)
"""

from __future__ import annotations

import importlib
from typing import Any

import pettingzoo

TASKS = ("patrol", "interception", "herding")
VERSIONED_MODULES = {task: f"{task}_v0" for task in TASKS}
_LAZY = {
    **{name: f"sb3_ranch.envs.{name}" for name in VERSIONED_MODULES.values()},
    "heuristics": "sb3_ranch.envs.heuristics",
}

__all__ = ["TASKS", "herding_v0", "interception_v0", "make_parallel_env", "make_vec_env", "patrol_v0"]


def make_parallel_env(task: str, **kwargs: Any) -> pettingzoo.ParallelEnv:
    """Build the parallel env of ``task`` (one of :data:`TASKS`).

    :param task: ``"patrol"``, ``"interception"`` or ``"herding"``
    :param kwargs: constructor arguments of the scenario (``n_robots``, ``n_cattle``, ``max_cycles``, ...)
    :return: a native PettingZoo ``ParallelEnv``
    """
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS}, got {task!r}")
    module = importlib.import_module(f"sb3_ranch.envs.{VERSIONED_MODULES[task]}")
    return module.parallel_env(**kwargs)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return importlib.import_module(_LAZY[name])
    if name == "make_vec_env":
        return importlib.import_module("sb3_ranch.envs.vector").make_vec_env
    raise AttributeError(f"module 'sb3_ranch.envs' has no attribute {name!r}")


def _register() -> None:
    for module in VERSIONED_MODULES.values():
        env_id = f"sb3_ranch/{module}"
        for env_type, entry in (("parallel", "parallel_env"), ("aec", "env")):
            registry = pettingzoo.env_registry.registration._get_registry(env_type)
            if env_id not in registry:
                pettingzoo.register(env_type, env_id, entry_point=f"sb3_ranch.envs.{module}:{entry}")


_register()
# Gymnasium ids (RanchPatrol-v0, ...) for RL Zoo and gymnasium tooling; cheap (gymnasium is already
# imported through pettingzoo), see sb3_ranch.registration.
import sb3_ranch.registration  # noqa: E402, F401
