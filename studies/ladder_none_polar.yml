# The hint ladder study (studies/coordination_ladder.py), level `none` with the learners' range-and-bearing
# input (policy_kwargs.features_extractor: entity_polar; docs/algorithm.md, "Input encoding of entity
# observations"): the env, its observation and reward are those of ladder_none.yml, only the network's input
# encoding differs. Run with
# `sb3-ranch compare --preset studies/ladder_none_polar.yml --out results/ladder_none_polar --jobs 2`.
# Seeds 200-204 are report seeds (the lever was tried on seed 100: docs/tuning/coordination.md).
name: ladder-none-polar
description: MADDQN and IDDQN at role_hints=none with the range-and-bearing input, the tuned files' settings, 5 seeds, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}}
