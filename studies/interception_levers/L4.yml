# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"): MADDQN with the
# range-and-bearing input and the difference-reward potential (studies/coordination_difference.yml's setting),
# its file's entry otherwise, one shared setting changed: a longer budget, 1M timesteps (exploration keeps its
# fraction of the run).
# sb3-ranch compare --preset studies/interception_levers/L4.yml --out results/interception_levers/L4 --jobs 2
name: interception-levers-L4
description: MADDQN on interception at role_hints=none, polar input, difference potential; tuning seed 100, 1M timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 1000000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
