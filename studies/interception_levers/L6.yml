# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"): MADDQN with the
# range-and-bearing input and the difference-reward potential (studies/coordination_difference.yml's setting),
# its file's entry otherwise, one setting changed: the guard ring's points as entity slots in the observation
# (`guard_slots`: the points the potential asks the team to cover, a function of the herd centre alone).
# sb3-ranch compare --preset studies/interception_levers/L6.yml --out results/interception_levers/L6 --jobs 2
name: interception-levers-L6
description: MADDQN on interception at role_hints=none, polar input, difference potential; guard_slots; tuning seed 100, 300k timesteps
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
  guard_slots: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
