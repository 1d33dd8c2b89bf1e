# A copy of zoo_hparams/iddqn.yml at commit 77133af, read by tests/experiments/test_pinned_runs.py, with
# target_update_interval stated as SB3 applies it (the same schedule as the 2 and 1000 of that commit) and
# IDDQN's admission default of that commit written out (admit_all_until_full: false).
# sb3_ranch IDDQN, the paper's improved Double DQN (TS staging, value admission eq. (4), eviction
# eq. (5), balanced sampling eq. (6), adaptive target update), under parameter sharing.
# The TS buffer's constants (K, chi, beta, phi, eta, w, mu, z, epsilon: not given by the paper) keep the
# buffer's documented defaults (not tuned). Ablations switch one use_* flag off (key-by-key overrides).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/registration.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere,
# policy_kwargs is a mapping, unknown keys are errors.
#
# Tuned per task on MADDQN (the DDQN baseline, never on IDDQN) and shared by every DQN-family row
# (IDDQN, MADDQN, MADQN, PER-DDQN): docs/experiments.md, "Measured results"; docs/tuning/<task>.md the decisions and their evidence.
# The env kwargs switch on the learnable env settings (docs/environments.md, "Learnable settings"):
# an action held for decision_interval control steps of 0.2 s (gamma is per decision), the robot's
# one-hot index and role target in its observation, and the shaped reward (task events + potential
# shaping with the learner's gamma). The paper's literal values (gamma 0.9, batch 128, lr 0.006,
# tau 0.01, TN interval 2, 32x32, buffer 1e5, one decision per 0.2 s, eqs. (8)-(10) rewards) are the
# rows IDDQN-paper / MADDQN-paper and the `paper` preset (sb3_ranch/experiments/algorithms.py).
# One vec-env step of a ranch env is n_envs x n_robots SB3 timesteps (robot decisions).
RanchPatrol-v0:
  n_timesteps: 350000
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
  target_update_interval: 12  # SB3 timesteps: one update per vec-env step (4 games x 3 robots)
  exploration_fraction: 0.3
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  adaptive_target_update: true
  replay_buffer_kwargs:
    admission_ratio: 0.7
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: true
    admit_all_until_full: false  # the class default of that commit, written out since the class's moved
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    obs_role_target: true
    reward_mode: shaped
    shaping_gamma: 0.95
RanchInterception-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 128
  tau: 1.0
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  target_update_interval: 996  # SB3 timesteps: every 83 vec-env steps of 12 (SB3 counts whole steps)
  exploration_fraction: 0.2
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  adaptive_target_update: true
  replay_buffer_kwargs:
    admission_ratio: 0.7
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: true
    admit_all_until_full: false  # the class default of that commit, written out since the class's moved
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    obs_role_target: true
    reward_mode: shaped
    shaping_gamma: 0.95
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
  target_update_interval: 12  # SB3 timesteps: one update per vec-env step (4 games x 3 robots)
  exploration_fraction: 0.15
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  adaptive_target_update: true
  replay_buffer_kwargs:
    admission_ratio: 0.7
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: true
    admit_all_until_full: false  # the class default of that commit, written out since the class's moved
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 10
    obs_agent_id: true
    obs_role_target: true
    reward_mode: shaped
    shaping_gamma: 0.97
