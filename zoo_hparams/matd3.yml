# sb3_ranch MATD3 (TD3 with centralised twin critics over every robot's observation and action of a game
# copy, a shared actor with the robot's one-hot index; Ackermann et al. 2019), trained on the team reward
# (the sum of the robots' rewards) from joint transitions of sb3_ranch.envs.joint.make_joint_vec_env with
# continuous actions (one SB3 env per game copy). Tuned with the CTDE rows' equal
# budget (docs/tuning/ctde.md; each chosen value marked at its key); otherwise ISTD3's values (td3.yml)
# carried over to joint units. Units differ from td3.yml: a timestep here is one joint
# transition (one game step of one copy, all 3 robots), there one robot transition. So n_timesteps and
# learning_starts are td3.yml's / 3 (the same game steps), buffer_size counts joint transitions, batch_size
# 64 joint transitions holds 192 robot transitions (td3.yml: 128), train_freq and gradient_steps are per
# vector step of n_envs copies as there. noise_type / noise_std are one robot's exploration noise (every
# robot draws its own). policy_kwargs: net_arch as in td3.yml for actor and critics (a critic's input is
# the 3 robots' observations and actions). RL-Zoo format, read with yaml.safe_load.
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
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.2
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: difference  # each robot's own share of the cover potential (docs/environments.md)
    shaping_gamma: 0.95
    continuous_actions: true
RanchInterception-v0:
  n_timesteps: 100000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.001
  buffer_size: 100000
  learning_starts: 667
  batch_size: 64
  tau: 0.01
  gamma: 0.95
  train_freq: 4
  gradient_steps: 8
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.1  # tuned (docs/tuning/ctde.md, setting T2)
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 5
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: difference  # each robot's own share of the cover potential (docs/environments.md)
    shaping_gamma: 0.95
    continuous_actions: true
RanchHerding-v0:
  n_timesteps: 100000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.001
  buffer_size: 100000
  learning_starts: 1667
  batch_size: 64
  tau: 0.01
  gamma: 0.97
  train_freq: 4
  gradient_steps: 2
  policy_delay: 2
  target_policy_noise: 0.1
  target_noise_clip: 0.5
  noise_type: normal
  noise_std: 0.2
  policy_kwargs:
    features_extractor: entity_polar  # range and bearing of every slot (docs/algorithm.md)
    net_arch: [64, 64]
  env_kwargs:
    n_robots: 3
    decision_interval: 10
    obs_agent_id: true
    role_hints: none  # no hint: raw entity slots (docs/environments.md, "The hint ladder")
    reward_mode: shaped
    shaping_gamma: 0.97
    continuous_actions: true
