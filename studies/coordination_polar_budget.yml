# Coordination levers combined at role_hints=none (docs/tuning/coordination.md): the range-and-bearing input
# (policy_kwargs.features_extractor: entity_polar) with a longer budget on interception, the task whose
# curve still rose at 300k with it. A shared setting, so tried on MADDQN alone; tuning seed 100.
# sb3-ranch compare --preset studies/coordination_polar_budget.yml --out results/coordination_polar_budget --jobs 2
name: coordination-polar-budget
description: MADDQN at role_hints=none with the range-and-bearing input, interception, tuning seed 100, 1M timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 1000000
eval_episodes: 20
eval_freq: 250000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
