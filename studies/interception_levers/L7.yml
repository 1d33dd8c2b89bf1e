# Interception's levers at role_hints=local (docs/tuning/coordination.md, "Levers at `none`"): MADDQN with the
# range-and-bearing input and the difference-reward potential (studies/coordination_difference.yml's setting),
# its file's entry otherwise, one setting changed: level `local` (the env's per-target distance, share of
# teammates closer and unit vector) with the guard ring's points as slots and their local features
# (`guard_slots`).
# sb3-ranch compare --preset studies/interception_levers/L7.yml --out results/interception_levers/L7 --jobs 2
name: interception-levers-L7
description: MADDQN on interception at role_hints=local, polar input, difference potential; local + guard_slots; tuning seed 100, 300k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 300000
env_kwargs:
  role_hints: local
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  guard_slots: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
