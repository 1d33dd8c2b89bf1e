# sb3_ranch IDDQN, the paper's improved Double DQN (TS staging, value admission eq. (4), eviction
# eq. (5), balanced sampling eq. (6), adaptive target update), under parameter sharing.
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/registration.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere,
# policy_kwargs is a mapping, unknown keys are errors.
#
# The TS buffer (sb3_ranch.buffers.TSValueReplayBuffer) is IDDQN's default replay_buffer_class; its
# other constants (K, chi, beta, phi, eta, w, mu, z, epsilon: not given by the paper) keep the
# buffer's documented defaults. Ablations switch one use_* flag off (key-by-key overrides).
# Paper values (shared by all compared algorithms): gamma 0.9, batch 128, learning rate 0.006,
# "TN learning rate" 0.01 -> tau, "TN update interval" 2 -> target_update_interval, hidden layers
# 32 x 32, buffer 1e5, 3 robots. Not given by the paper: learning_starts, train_freq, exploration
# schedule (SB3-style choices below). n_timesteps is a small default; presets and -n override it.
# One vec-env step of a ranch env is n_envs x n_robots SB3 timesteps.
RanchPatrol-v0: &iddqn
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
  target_update_interval: 2
  exploration_fraction: 0.2
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  adaptive_target_update: true
  replay_buffer_kwargs:
    admission_ratio: 0.7
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: true
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    net_arch: [32, 32]
  env_kwargs:
    n_robots: 3
RanchInterception-v0:
  <<: *iddqn
RanchHerding-v0:
  <<: *iddqn
