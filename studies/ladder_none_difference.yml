# The hint ladder study (studies/coordination_ladder.py), level `none` with the range-and-bearing input and
# the difference-reward potential (reward_mode="difference", docs/environments.md, "Difference-reward
# potential"): the observation is ladder_none.yml's, the reward's events are those of "shaped", and each
# robot's cover potential is its own share of the team's. Patrol first: on tuning seed 100 it moved patrol
# (docs/tuning/coordination.md) and left interception below Greedy; interception's runs give the learners'
# figure beside VDN's at the same setting (studies/ctde_none_interception.yml). Seeds 200-204 are report seeds.
# `sb3-ranch compare --preset studies/ladder_none_difference.yml --out results/ladder_none_difference --jobs 2`
name: ladder-none-difference
description: MADDQN and IDDQN on patrol and interception at role_hints=none with the difference-reward potential and the range-and-bearing input, 5 report seeds, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [patrol, interception]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}}
