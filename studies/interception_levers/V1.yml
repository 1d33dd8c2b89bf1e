# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"), VDN (the row
# closest to 80 % there): the range-and-bearing input and the difference-reward potential, its file's entry
# otherwise; one setting changed from V0: gamma 0.99 per decision (the potential's shaping_gamma with it).
# sb3-ranch compare --preset studies/interception_levers/V1.yml --out results/interception_levers/V1 --jobs 2
name: interception-levers-V1
description: VDN on interception at role_hints=none, polar input, difference potential; gamma 0.99; tuning seed 100, 300k timesteps
algorithms: [VDN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 300000      # robot transitions (VDN trains a third as many joint transitions)
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  shaping_gamma: 0.99
hyperparameters:
  VDN: {policy_kwargs: {features_extractor: entity_polar}, gamma: 0.99}
