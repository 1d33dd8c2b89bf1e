# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"): MADDQN with the
# range-and-bearing input and the difference-reward potential (studies/coordination_difference.yml's setting),
# its file's entry otherwise; changed: the team's reward for every robot at VDN's budget of the lever V2
# (common_reward: every robot learns from the sum of the robots' rewards, the signal VDN's team Q is trained on).
# sb3-ranch compare --preset studies/interception_levers/L9.yml --out results/interception_levers/L9 --jobs 2
name: interception-levers-L9
description: MADDQN on interception at role_hints=none, polar input, difference potential, common reward; tuning seed 100, 900k timesteps (VDN's budget in robot transitions)
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 900000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  common_reward: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
