"""sb3-ranch: an improved Double DQN for ranch robots, as a Stable-Baselines3 plugin.

``from sb3_ranch import IDDQN`` works like ``from sb3_contrib import QRDQN``. Algorithms are imported
lazily (PEP 562) so that ``import sb3_ranch.envs`` does not pay for torch, and vice versa.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY_ATTRIBUTES = {
    "DDQN": "sb3_ranch.algos.ddqn",
    "IDDQN": "sb3_ranch.algos.iddqn",
    "MAPPO": "sb3_ranch.algos.mappo",
    "MATD3": "sb3_ranch.algos.matd3",
    "QMIX": "sb3_ranch.algos.qmix",
    "VDN": "sb3_ranch.algos.vdn",
    "make_joint_vec_env": "sb3_ranch.envs.joint",
    "TSValueReplayBuffer": "sb3_ranch.buffers",
    "PrioritizedReplayBuffer": "sb3_ranch.buffers",
    "make_vec_env": "sb3_ranch.envs",
}

__all__ = [
    "DDQN",
    "IDDQN",
    "MAPPO",
    "MATD3",
    "QMIX",
    "VDN",
    "PrioritizedReplayBuffer",
    "TSValueReplayBuffer",
    "__version__",
    "make_joint_vec_env",
    "make_vec_env",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY_ATTRIBUTES:
        return getattr(importlib.import_module(_LAZY_ATTRIBUTES[name]), name)
    raise AttributeError(f"module 'sb3_ranch' has no attribute {name!r}")
