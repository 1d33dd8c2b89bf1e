# Interception's levers at role_hints=none on tuning seeds 100-102 (docs/tuning/coordination.md, "Levers at
# `none`"): MADDQN (the row the shared settings are tuned on) with the range-and-bearing input, the
# difference-reward potential and the team's summed reward for every robot (common_reward), plus
# gamma 0.99 per decision and the potential's shaping_gamma with it (the lever L3), 300k timesteps.
# sb3-ranch compare --preset studies/interception_screen/common_reward_gamma099.yml --out results/interception_screen/common_reward_gamma099 --jobs 2
name: interception-screen-common-reward-gamma099
description: MADDQN on interception at role_hints=none, polar input, difference potential, common reward, gamma 0.99; tuning seeds 100-102, 300k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100, 101, 102]  # tuning seeds: never reported seeds
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 300000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  common_reward: true
  shaping_gamma: 0.99
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}, gamma: 0.99}
