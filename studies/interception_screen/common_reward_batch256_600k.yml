# Interception's levers at role_hints=none on tuning seeds 100-104 (docs/tuning/coordination.md, "Levers at
# `none`"): MADDQN (the row the shared settings are tuned on) with the range-and-bearing input, the
# difference-reward potential and the team's summed reward for every robot (common_reward), plus
# a batch of 256 and twice the files' budget, 600k timesteps (exploration keeps its fraction of the run).
# sb3-ranch compare --preset studies/interception_screen/common_reward_batch256_600k.yml --out results/interception_screen/common_reward_batch256_600k --jobs 2
name: interception-screen-common-reward-batch256-600k
description: MADDQN on interception at role_hints=none, polar input, difference potential, common reward, batch 256; tuning seeds 100-104, 600k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100, 101, 102, 103, 104]  # tuning seeds: never reported seeds
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 600000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
  common_reward: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}, batch_size: 256}
