# SB3 TD3 on the continuous-action ranch envs (the paper's MATD3 baseline: one actor and twin critics
# shared by all robots, i.e. parameter sharing, not MADDPG-style centralised critics).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/tasks.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere.
#
# NOT tuned for TD3 itself (yet): it takes each task's shared values and env kwargs tuned on MADDQN
# (n_envs, lr, buffer, learning_starts, batch, gamma, train_freq, gradient_steps, net, decision interval,
# observation extras, shaped reward) and keeps tau 0.01 (TD3 has no hard target interval). Its own values
# are the paper's: "TN update interval 2" -> policy_delay 2, "noise variance of the target action 0.01"
# -> target_policy_noise = sqrt(0.01) = 0.1, "initial exploration variance 0.4" -> noise_std = 0.632.
# docs/experiments.md says what this means for the comparison. The paper's literal values: `paper` preset.
RanchPatrol-v0:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 0.0005
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 128
  tau: 0.01
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.632
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    obs_role_target: true
    obs_role_direction: true
    reward_mode: shaped
    shaping_gamma: 0.95
    continuous_actions: true
RanchInterception-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 128
  tau: 0.01
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.632
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    obs_role_target: true
    obs_role_direction: true
    reward_mode: shaped
    shaping_gamma: 0.95
    continuous_actions: true
RanchHerding-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 128
  tau: 0.01
  gamma: 0.97
  train_freq: 4
  gradient_steps: 2
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.632
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 10
    obs_agent_id: true
    obs_role_target: true
    reward_mode: shaped
    shaping_gamma: 0.97
    continuous_actions: true
