"""The ranch herding scenario: the env (``env.py``, its documentation) on its task (``task.py``: the pen,
the herd's share in it, success), its reward terms (``rewards.py``) and compiled kernels (``kernels.py``),
the drive point a robot computes from its own observation (``drive.py``).

Importing the package gives the names of ``env.py``.
"""

from sb3_ranch.envs.herding.env import (
    DRIVE_BEHIND,
    DRIVE_SPACING,
    HERD_SHAPING,
    PROGRESS_BONUS,
    PROGRESS_RING,
    ROLE_ORDER,
    ROLE_RANGE,
    ROLE_SHAPING,
    SUCCESS_BONUS,
    HerdingEnv,
)

__all__ = [
    "DRIVE_BEHIND",
    "DRIVE_SPACING",
    "HERD_SHAPING",
    "HerdingEnv",
    "PROGRESS_BONUS",
    "PROGRESS_RING",
    "ROLE_ORDER",
    "ROLE_RANGE",
    "ROLE_SHAPING",
    "SUCCESS_BONUS",
]
