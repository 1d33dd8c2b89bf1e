# sb3_ranch IDDQN, the paper's improved Double DQN (TS staging, value admission eq. (4), balanced
# sampling eq. (6), refresh, adaptive target update), under parameter sharing, with the class's mechanism
# defaults (the standard suite's choice, docs/replay_buffer.md): eq. (4) admission only once the ER is full
# and FIFO eviction; the paper's admission from the first flush and eq. (5) eviction are the rows
# IDDQN-paper-mechanisms (this file otherwise) and IDDQN-paper (the paper's hyperparameters too).
# The TS buffer's constants (K, chi, beta, phi, eta, w, mu, z, epsilon: not given by the paper) keep the
# buffer's documented defaults (not tuned). Ablations switch one use_* flag off (key-by-key overrides).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/tasks.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere,
# policy_kwargs is a mapping, unknown keys are errors.
#
# Tuned per task on MADDQN (the DDQN baseline, never on IDDQN) and shared by every DQN-family row
# (IDDQN, MADDQN, MADQN, PER-DDQN): docs/experiments.md, "Measured results"; docs/tuning/<task>.md the decisions and their evidence.
# The env kwargs switch on the learnable env settings (docs/environments.md, "Learnable settings"):
# an action held for decision_interval control steps of 0.2 s (gamma is per decision), the robot's
# one-hot index, the hint level role_hints (docs/environments.md, "The hint ladder": `none` on every task,
# no hint at all, with the network's range-and-bearing input (policy_kwargs.features_extractor:
# entity_polar), where both learners pass 80 %) and the shaped reward (task events + potential shaping with
# the learner's gamma; patrol and interception reward_mode difference: each robot's potential is its own
# share of the team's cover; interception also common_reward, every robot learning from the team's summed
# reward, with batch 256 and 600k timesteps: docs/tuning/coordination.md, "Levers at `none`"). The paper's
# literal values (gamma 0.9, batch 128, lr 0.006,
# tau 0.01, TN interval 2, 32x32, buffer 1e5, one decision per 0.2 s, eqs. (8)-(10) rewards) are the
# rows IDDQN-paper / MADDQN-paper and the `paper` preset (sb3_ranch/experiments/algorithms.py).
# One vec-env step of a ranch env is n_envs x n_robots SB3 timesteps (robot decisions).
# optimizer_kwargs.fused: torch's fused Adam, the same Adam in one kernel per step (~12 % less CPU per
# gradient step, other rounding than the default loop, so other bits: a declared change with its learning
# check in docs/benchmarks.md, "Design decisions"); needs torch >= 2.4 and CPU or CUDA tensors.
RanchPatrol-v0:
  n_timesteps: 300000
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
    admit_all_until_full: true  # eq. (4) selects once the ER is full (class default; the paper: from the start)
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: false  # FIFO overwrite (class default; the paper: eq. (5))
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
    optimizer_kwargs:
      fused: true
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: difference  # each robot's own share of the cover potential (docs/environments.md)
    shaping_gamma: 0.95
RanchInterception-v0:
  n_timesteps: 600000
  n_envs: 4
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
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
    admit_all_until_full: true  # eq. (4) selects once the ER is full (class default; the paper: from the start)
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: false  # FIFO overwrite (class default; the paper: eq. (5))
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
    optimizer_kwargs:
      fused: true
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: difference  # each robot's own share of the cover potential (docs/environments.md)
    common_reward: true  # every robot learns from the team's summed reward (docs/environments.md)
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
    admit_all_until_full: true  # eq. (4) selects once the ER is full (class default; the paper: from the start)
    use_ts_staging: true
    use_value_admission: true
    use_value_eviction: false  # FIFO overwrite (class default; the paper: eq. (5))
    use_balanced_sampling: true
    use_refresh: true
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
    optimizer_kwargs:
      fused: true
  env_kwargs:
    n_robots: 3
    decision_interval: 10
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: shaped
    shaping_gamma: 0.97
