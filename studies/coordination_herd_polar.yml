# Coordination lever "herd-centred input" at role_hints=none on interception (docs/tuning/coordination.md,
# "Levers at `none`"): the range-and-bearing input plus every slot's range and bearing seen from the herd
# centre (policy_kwargs.features_extractor: entity_polar_herd, docs/algorithm.md), with the difference-reward
# potential; the observation is none's, unchanged. Interception only: the learners there wait in one spot
# near the herd where Claim spreads around it (studies/interception_anatomy.py). Tuning seed 100.
# sb3-ranch compare --preset studies/coordination_herd_polar.yml --out results/coordination_herd_polar --jobs 2
name: coordination-herd-polar
description: MADDQN and IDDQN on interception at role_hints=none with the herd-centred range-and-bearing input and the difference-reward potential, tuning seed 100, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar_herd}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar_herd}}
