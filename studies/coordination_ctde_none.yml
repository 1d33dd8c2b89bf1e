# Coordination lever "centralised training" at role_hints=none on interception (docs/tuning/coordination.md,
# "Levers at none"): the rows whose files already learn patrol at none (IPPO, MAPPO, VDN: patrol's entries
# run none + the range-and-bearing input + reward_mode="difference"), on interception with that same
# setting, tuning seed 100. The chosen settings of their files are otherwise unchanged.
# sb3-ranch compare --preset studies/coordination_ctde_none.yml --out results/coordination_ctde_none --jobs 2
name: coordination-ctde-none
description: IPPO, MAPPO and VDN on interception at role_hints=none with the difference-reward potential and the range-and-bearing input, tuning seed 100, 300k timesteps
algorithms: [IPPO, MAPPO, VDN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  "*": {policy_kwargs: {features_extractor: entity_polar}}
