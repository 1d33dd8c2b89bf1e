"""Algorithms: :class:`DDQN` (Double DQN) and :class:`IDDQN` (the paper's improved DDQN), SB3 ``DQN``
subclasses in sb3-contrib's layout (one package per algorithm)."""

from sb3_ranch.algos.ddqn import DDQN
from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.algos.target_update import AdaptiveTargetUpdate, AdaptiveTargetUpdateConfig

__all__ = ["DDQN", "IDDQN", "AdaptiveTargetUpdate", "AdaptiveTargetUpdateConfig"]
