"""The ranch patrol scenario: the env (``env.py``, its documentation) on its task (``task.py``: waypoints,
open targets, success and failure), its reward terms (``rewards.py``) and compiled kernels (``kernels.py``).

Importing the package gives the names of ``env.py`` and ``task.py``.
"""

from sb3_ranch.envs.patrol.env import (
    FAILURE_PENALTY,
    SHAPING_SCALE,
    SUCCESS_BONUS,
    TARGET_BONUS,
    PatrolEnv,
)
from sb3_ranch.envs.patrol.task import GUARD_RADIUS, PatrolEvents, spaced_points

__all__ = [
    "FAILURE_PENALTY",
    "GUARD_RADIUS",
    "PatrolEnv",
    "PatrolEvents",
    "SHAPING_SCALE",
    "SUCCESS_BONUS",
    "TARGET_BONUS",
    "spaced_points",
]
