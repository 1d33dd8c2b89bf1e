# sb3_ranch QMIX (a monotonic mixing network of the global state over the robots' Q, Double-Q targets),
# trained on the team reward (the sum of the robots' rewards) from joint transitions of
# sb3_ranch.envs.joint.make_joint_vec_env (one SB3 env per game copy). Tuned with the CTDE rows' equal
# budget (docs/tuning/ctde.md; each chosen value marked at its key); otherwise MADDQN's tuned values
# (ddqn.yml) carried over to joint units. Units differ from ddqn.yml:
# a timestep here is one joint transition (one game step of one copy, all 3 robots), there one robot
# transition. So n_timesteps is ddqn.yml's / 3 (the same game steps), buffer_size and learning_starts count
# joint transitions, batch_size 64 joint transitions holds 192 robot transitions (ddqn.yml: 128), train_freq
# and gradient_steps are per vector step of n_envs copies as there, and target_update_interval is ddqn.yml's
# in game steps (<= n_envs: every vector step). policy_kwargs: the agent network's net_arch and fused Adam
# as in ddqn.yml; its one-hot robot index (agent_id, default on) repeats the env's obs_agent_id. RL-Zoo
# format, read with yaml.safe_load.
RanchPatrol-v0:
  n_timesteps: 100000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.0005
  buffer_size: 100000
  learning_starts: 1667
  batch_size: 64
  tau: 0.01
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  target_update_interval: 4
  exploration_fraction: 0.3
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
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
  n_timesteps: 100000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.001
  buffer_size: 100000
  learning_starts: 667
  batch_size: 64
  tau: 1.0
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  target_update_interval: 333
  exploration_fraction: 0.2
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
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
RanchHerding-v0:
  n_timesteps: 100000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.002  # tuned (docs/tuning/ctde.md, setting T1)
  buffer_size: 100000
  learning_starts: 1667
  batch_size: 64
  tau: 0.01
  gamma: 0.97
  train_freq: 4
  gradient_steps: 2
  target_update_interval: 4
  exploration_fraction: 0.15
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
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
