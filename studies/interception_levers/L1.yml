# Interception's levers at role_hints=none (docs/tuning/coordination.md, "Levers at `none`"): MADDQN with the
# range-and-bearing input and the difference-reward potential (studies/coordination_difference.yml's setting),
# its file's entry otherwise, one shared setting changed: patrol's learner settings at the same level
# (learning rate 5e-4, soft target tau 0.01 every 12 steps, exploration 0.3 of the run, learning starts 5000).
# sb3-ranch compare --preset studies/interception_levers/L1.yml --out results/interception_levers/L1 --jobs 2
name: interception-levers-L1
description: MADDQN on interception at role_hints=none, polar input, difference potential; patrol's learner settings; tuning seed 100, 300k timesteps
algorithms: [MADDQN]
tasks: [interception]
seeds: [100]            # tuning seed: never a reported seed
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
  MADDQN:
    policy_kwargs: {features_extractor: entity_polar}
    learning_rate: 0.0005
    tau: 0.01
    target_update_interval: 12
    exploration_fraction: 0.3
    learning_starts: 5000
