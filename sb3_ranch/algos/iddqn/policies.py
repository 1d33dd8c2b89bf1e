"""Policies of :class:`~sb3_ranch.algos.iddqn.IDDQN`: the same Q-networks as DDQN (SB3's DQN networks, with
DDQN's cheaper mode switch; :mod:`sb3_ranch.algos.ddqn.policies`).

The paper's improvements are in the replay buffer and the target update, not in the network; IDDQN only
changes the default hidden layers to the paper's 32 x 32 (through ``policy_kwargs``).
"""

from sb3_ranch.algos.ddqn.policies import CnnPolicy, DQNPolicy, MlpPolicy, MultiInputPolicy, QNetwork

__all__ = ["CnnPolicy", "DQNPolicy", "MlpPolicy", "MultiInputPolicy", "QNetwork"]
