# Coordination lever "credit" at role_hints=none (docs/tuning/coordination.md): reward_mode="difference", the
# shaped reward with each robot's cover potential its own share of the team's cover (the difference reward
# as a potential, envs/core/coverage.py marginal_cover), beside the range-and-bearing input of the shipped
# herding entry; the observation is none's, unchanged.
# sb3-ranch compare --preset studies/coordination_difference.yml --out results/coordination_difference --jobs 2
name: coordination-difference
description: MADDQN and IDDQN at role_hints=none with the difference-reward potential and the range-and-bearing input, tuning seed 100, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [patrol, interception]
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
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}}
