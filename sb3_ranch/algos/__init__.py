"""Algorithms: :class:`DDQN` (Double DQN) and :class:`IDDQN` (the paper's improved DDQN), SB3 ``DQN``
subclasses, the value-decomposition learners :class:`VDN` and :class:`QMIX` (SB3 off-policy algorithms
on joint transitions), :class:`MATD3` (TD3 with centralised critics, on joint transitions) and
:class:`MAPPO` (PPO with a value function of the global state), in sb3-contrib's layout (one package per
algorithm)."""

from sb3_ranch.algos.ddqn import DDQN
from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.algos.mappo import MAPPO
from sb3_ranch.algos.matd3 import MATD3
from sb3_ranch.algos.qmix import QMIX
from sb3_ranch.algos.target_update import AdaptiveTargetUpdate, AdaptiveTargetUpdateConfig
from sb3_ranch.algos.vdn import VDN

__all__ = [
    "DDQN",
    "IDDQN",
    "MAPPO",
    "MATD3",
    "QMIX",
    "VDN",
    "AdaptiveTargetUpdate",
    "AdaptiveTargetUpdateConfig",
]
