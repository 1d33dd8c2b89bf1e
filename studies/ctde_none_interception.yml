# The coordination lever "centralised training" on interception's report seeds: VDN (team reward, joint
# transitions, the sum of the robots' Q) at role_hints=none with the range-and-bearing input and the
# difference-reward potential, the setting where on tuning seed 100 it reached 70 % against MADDQN's 55 %
# (studies/coordination_ctde_none.yml; docs/tuning/coordination.md, "Levers at `none`"). Its file otherwise
# unchanged. Seeds 200-204 are report seeds.
# sb3-ranch compare --preset studies/ctde_none_interception.yml --out results/ctde_none_interception --jobs 2
name: ctde-none-interception
description: VDN on interception at role_hints=none with the difference-reward potential and the range-and-bearing input, 5 report seeds, 300k timesteps
algorithms: [VDN]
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
hyperparameters:
  VDN: {policy_kwargs: {features_extractor: entity_polar}}
