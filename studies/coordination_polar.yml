# Coordination lever "input encoding" at role_hints=none (docs/tuning/coordination.md): the learners' network
# reads every entity slot's range and bearing beside the raw slots (policy_kwargs.features_extractor:
# entity_polar, sb3_ranch/algos/entity_features.py); the env, its reward and the shipped settings are unchanged.
# sb3-ranch compare --preset studies/coordination_polar.yml --out results/coordination_polar --jobs 2
name: coordination-polar
description: MADDQN and IDDQN at role_hints=none with the range-and-bearing input, tuning seed 100, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}}
