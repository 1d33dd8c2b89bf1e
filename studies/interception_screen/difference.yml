# Interception's levers at role_hints=none on two more tuning seeds (docs/tuning/coordination.md, "Levers at
# `none`"): one seed's 20 episodes resolve about 20 points, so a lever that leads on seed 100 is screened on
# seeds 101-102 beside the reference before it goes to the report seeds. MADDQN, the range-and-bearing input
# and the difference-reward potential (the lever L0, the reference), 300k timesteps.
# sb3-ranch compare --preset studies/interception_screen/difference.yml --out results/interception_screen/difference --jobs 2
name: interception-screen-difference
description: MADDQN on interception at role_hints=none, polar input, difference potential; tuning seeds 101-102, 300k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [101, 102]       # tuning seeds: never reported seeds
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
n_timesteps: 300000
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: difference
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
