# Interception's levers at role_hints=none on tuning seeds 100-102 (docs/tuning/coordination.md, "Levers at
# `none`"): MADDQN (the row the shared settings are tuned on) with the range-and-bearing input, the
# difference-reward potential and the team's summed reward for every robot (common_reward), plus
# a batch of 256 and exploration over 0.4 of the run (against 0.2).
# sb3-ranch compare --preset studies/interception_screen/common_reward_batch256_explore04.yml --out results/interception_screen/common_reward_batch256_explore04 --jobs 2
name: interception-screen-common-reward-batch256-explore04
description: MADDQN on interception at role_hints=none, polar input, difference potential, common reward, batch 256, exploration 0.4; tuning seeds 100-102, 300k timesteps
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
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}, batch_size: 256, exploration_fraction: 0.4}
