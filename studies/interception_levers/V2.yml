# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"), VDN (the row
# closest to 80 % there): the range-and-bearing input and the difference-reward potential, its file's entry
# otherwise; one setting changed from V0: three times the budget (900k robot transitions, 300k joint;
# exploration keeps its fraction of the run).
# sb3-ranch compare --preset studies/interception_levers/V2.yml --out results/interception_levers/V2 --jobs 2
name: interception-levers-V2
description: VDN on interception at role_hints=none, polar input, difference potential; tuning seed 100, 900k timesteps
algorithms: [VDN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 900000      # robot transitions (VDN trains a third as many joint transitions)
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  VDN: {policy_kwargs: {features_extractor: entity_polar}}
