# VDN on interception at role_hints=none with the range-and-bearing input and the difference-reward
# potential at three times its file's budget (900k robot transitions, 300k joint; exploration keeps its
# fraction of the run): the interception lever that reached 90 % on tuning seed 100
# (studies/interception_levers/V2.yml, docs/tuning/coordination.md, "Levers at `none`"), on the report seeds.
# Written down before they ran: a 5-seed mean of 80 % or more means value decomposition learns interception
# without hints at this budget; the files keep their levels either way (every row runs the files' levels).
# sb3-ranch compare --preset studies/ctde_none_interception_budget.yml --out results/ctde_none_interception_budget --jobs 2
name: ctde-none-interception-budget
description: VDN on interception at role_hints=none with the range-and-bearing input and the difference-reward potential, 900k timesteps (300k joint transitions), 5 report seeds
algorithms: [VDN]
tasks: [interception]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 900000
eval_episodes: 20
eval_freq: 150000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  VDN: {policy_kwargs: {features_extractor: entity_polar}}
