# Interception's levers at role_hints=none on two more tuning seeds (docs/tuning/coordination.md, "Levers at
# `none`"): one seed's 20 episodes resolve about 20 points, so a lever that leads on seed 100 is screened on
# seeds 101-102 beside the reference before it goes to the report seeds. MADDQN, the range-and-bearing input
# and the difference-reward potential and every robot learning from the team's summed reward (common_reward, the lever L8), 300k timesteps.
# sb3-ranch compare --preset studies/interception_screen/common_reward.yml --out results/interception_screen/common_reward --jobs 2
name: interception-screen-common-reward
description: MADDQN on interception at role_hints=none, polar input, difference potential, common reward; tuning seeds 101-102, 300k timesteps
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
  common_reward: true
hyperparameters:
  MADDQN: {policy_kwargs: {features_extractor: entity_polar}}
