# MADDQN and IDDQN on interception at role_hints=none with the range-and-bearing input, the difference-reward
# potential, the team's summed reward for every robot (common_reward: true) and a batch of 256, the shared
# setting that lifted MADDQN on the tuning seeds 100-102 (docs/tuning/coordination.md, "Levers at `none`"),
# on the report seeds at the files' budget. Written down before they ran: interception's files move to this
# setting iff both learners' 5-seed means reach 80 % and lead Greedy by 20 points; otherwise they keep
# `direction`.
# sb3-ranch compare --preset studies/interception_common_reward_batch256.yml --out results/interception_common_reward_batch256 --jobs 2
name: interception-common-reward-batch256
description: MADDQN and IDDQN on interception at role_hints=none, polar input, difference potential, common reward, batch 256, 5 report seeds, 300k timesteps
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
  common_reward: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}, batch_size: 256}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}, batch_size: 256}
