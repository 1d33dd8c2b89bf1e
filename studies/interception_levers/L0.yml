# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"): setting L0, the
# reference the others change one thing of: MADDQN with the range-and-bearing input and the difference-reward
# potential, its file's entry otherwise (the interception run of studies/coordination_difference.yml, whose
# spec it repeats).
# sb3-ranch compare --preset studies/interception_levers/L0.yml --out results/interception_levers/L0 --jobs 2
name: interception-levers-L0
description: MADDQN on interception at role_hints=none, polar input, difference potential; tuning seed 100, 300k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 300000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
