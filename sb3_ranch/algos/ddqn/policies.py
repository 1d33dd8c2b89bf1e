"""Policies of :class:`~sb3_ranch.algos.ddqn.DDQN`: SB3's DQN Q-networks, unchanged.

Double DQN (van Hasselt et al. 2016) changes only how the target is computed (eq. (7) of the paper), not
the network, so the policies are SB3's own; they are re-exported here so that ``DDQN.policy_aliases`` and
saved models name a module of this package, as in sb3-contrib.
"""

from stable_baselines3.dqn.policies import CnnPolicy, DQNPolicy, MlpPolicy, MultiInputPolicy, QNetwork

__all__ = ["CnnPolicy", "DQNPolicy", "MlpPolicy", "MultiInputPolicy", "QNetwork"]
