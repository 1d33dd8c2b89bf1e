# SB3 TD3 on the continuous-action ranch envs (the paper's MATD3 baseline: one actor and twin critics
# shared by all robots, i.e. parameter sharing, not MADDPG-style centralised critics).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/registration.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere.
#
# Paper values: gamma 0.9, batch 128, learning rate 0.006, tau 0.01 ("TN learning rate"), hidden
# layers 32 x 32, buffer 1e5, 3 robots. "TN update interval 2" -> policy_delay 2 (TD3 updates actor
# and targets every policy_delay critic steps). The paper's "noise variance of the target action 0.01"
# -> target_policy_noise = sqrt(0.01) = 0.1 (SB3 takes a standard deviation) and its "initial
# exploration variance 0.4" -> noise_std = sqrt(0.4) = 0.632 (constant: SB3 has no noise decay).
RanchPatrol-v0: &td3
  n_timesteps: 30000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.006
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 128
  tau: 0.01
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.632
  policy_kwargs:
    net_arch: [32, 32]
  env_kwargs:
    n_robots: 3
    continuous_actions: true
RanchInterception-v0:
  <<: *td3
RanchHerding-v0:
  <<: *td3
