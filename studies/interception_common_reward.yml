# MADDQN and IDDQN on interception at role_hints=none with the range-and-bearing input, the difference-reward
# potential and the team's summed reward for every robot (common_reward: true), the lever that led on the
# tuning seeds (docs/tuning/coordination.md, "Levers at `none`": 75 / 75 / 80 % on seeds 100-102), on the
# report seeds at the files' budget. Written down before they ran: interception's files move to this setting
# iff both learners' 5-seed means reach 80 % and lead Greedy by 20 points; otherwise they keep `direction`.
# sb3-ranch compare --preset studies/interception_common_reward.yml --out results/interception_common_reward --jobs 2
name: interception-common-reward
description: MADDQN and IDDQN on interception at role_hints=none, polar input, difference potential, common reward, 5 report seeds, 300k timesteps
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
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
  IDDQN: {policy_kwargs: {features_extractor: entity_polar}}
