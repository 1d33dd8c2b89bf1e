"""The ranch livestock interception scenario: the env (``env.py``, its documentation) on its task
(``task.py``: the area, break-aways, turn-backs, success and failure), its reward terms (``rewards.py``) and
compiled kernels (``kernels.py``), its role targets (``roles.py``).

Importing the package gives the names of ``env.py`` and ``task.py``.
"""

from sb3_ranch.envs.interception.env import (
    FAILURE_PENALTY,
    GUARD_BONUS,
    GUARD_RADIUS,
    SHAPING_RANGE,
    SHAPING_SCALE,
    SUCCESS_BONUS,
    TURN_BONUS,
    TURN_TIME,
    InterceptionEnv,
)
from sb3_ranch.envs.interception.task import ROBOT_START_DISTANCE, InterceptionEvents

__all__ = [
    "FAILURE_PENALTY",
    "GUARD_BONUS",
    "GUARD_RADIUS",
    "InterceptionEnv",
    "InterceptionEvents",
    "ROBOT_START_DISTANCE",
    "SHAPING_RANGE",
    "SHAPING_SCALE",
    "SUCCESS_BONUS",
    "TURN_BONUS",
    "TURN_TIME",
]
