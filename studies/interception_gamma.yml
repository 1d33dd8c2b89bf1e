# Interception at role_hints=none with the range-and-bearing input, the difference-reward potential and a
# longer horizon, gamma 0.99 per decision (the shaping potential's gamma with it): the best of the levers on
# tuning seed 100 (studies/interception_levers/L3.yml, docs/tuning/coordination.md, "Levers at `none`"),
# MADDQN and IDDQN on the report seeds, their files' interception entries otherwise.
# Rule, written down before these seeds ran: interception's files move to this setting iff both learners'
# 5-seed means reach 80 %; otherwise they stay at `direction` and this is one more lever reported.
# sb3-ranch compare --preset studies/interception_gamma.yml --out results/interception_gamma --jobs 2
name: interception-gamma
description: MADDQN and IDDQN on interception at role_hints=none, polar input, difference potential, gamma 0.99, 5 report seeds, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [interception]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  shaping_gamma: 0.99
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}, gamma: 0.99}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}, gamma: 0.99}
