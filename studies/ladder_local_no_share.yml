# The hint ladder study (studies/coordination_ladder.py), an ablation of the `local` level: IDDQN at
# role_hints=local without the features that compare teammates' positions with the robot's own
# (`local_teammate_features: false`), to measure how much of the learned patrol coordination they carry.
# `sb3-ranch compare --preset studies/ladder_local_no_share.yml --out results/ladder_local_no_share --jobs 2`.
# Seeds 200-204 are report seeds (tuning used seed 100); the hyperparameters are the shipped files'.
name: ladder-local-no-share
description: IDDQN at role_hints=local without closer_teammates, the tuned files' settings, 5 seeds, 300k timesteps
algorithms: [IDDQN]
tasks: [patrol]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: local
  local_teammate_features: false
  obs_role_target: false
  obs_role_direction: false
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:   # the files' input encoding undone: these runs read the raw slots
  "*": {policy_kwargs: {features_extractor: null}}
