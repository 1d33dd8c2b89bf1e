"""Policies of :class:`~sb3_ranch.algos.ddqn.DDQN`: SB3's DQN Q-networks, unchanged.

Double DQN (van Hasselt et al. 2016) changes only how the target is computed (eq. (7) of the paper), not
the network, so the policies are SB3's own, re-exported here so that ``DDQN.policy_aliases`` and users
import them from this package, as in sb3-contrib. Saved models still reference the classes where they are
defined (``stable_baselines3.dqn.policies``), so a model loads wherever SB3 is installed.
"""

from stable_baselines3.dqn.policies import CnnPolicy, DQNPolicy, MlpPolicy, MultiInputPolicy, QNetwork

__all__ = ["CnnPolicy", "DQNPolicy", "MlpPolicy", "MultiInputPolicy", "QNetwork"]
