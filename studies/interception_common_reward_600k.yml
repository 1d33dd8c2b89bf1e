# MADDQN and IDDQN on interception at role_hints=none with the range-and-bearing input, the difference-reward
# potential, the team's summed reward for every robot (common_reward: true), a batch of 256 and 600k
# timesteps (twice the files' budget; exploration keeps its fraction of the run), the setting that took
# MADDQN to 80 % or more on its tuning seeds (docs/tuning/coordination.md, "Levers at `none`"), on the
# report seeds. Written down before they ran: interception's files move to this setting (for every row)
# iff both learners' 5-seed means reach 80 % and lead Greedy by 20 points; otherwise they keep `direction`.
# sb3-ranch compare --preset studies/interception_common_reward_600k.yml --out results/interception_common_reward_600k --jobs 2
name: interception-common-reward-600k
description: MADDQN and IDDQN on interception at role_hints=none, polar input, difference potential, common reward, batch 256, 5 report seeds, 600k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [interception]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 600000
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
