# sb3_ranch MAPPO (PPO with a shared actor on the robot's own observation and a value function of the
# robot's observation and its copy's global state, state()), trained on the team reward (the sum of the
# robots' rewards); every robot its own SB3 env (sb3_ranch.algos.mappo.make_robot_state_vec_env),
# discrete actions.
# Tuned with the centralised-training rows' equal budget (docs/tuning/ctde.md: four settings per task
# on tuning seed 100 at 150k timesteps); each chosen value is marked at its key. Otherwise SB3 PPO's defaults (lr 3e-4, 10 epochs, GAE 0.95, clip 0.2, value
# coefficient 0.5, grad norm 0.5, 64 x 64 tanh MLPs) except n_steps 256 per env and batch 256 (SB3: 2048
# and 64), a rollout of n_steps x n_envs x 3 robots = 3072 robot transitions, and an entropy coefficient
# of 0.01 (SB3: 0; rl_zoo3 uses 0.01 for some discrete tasks, e.g. LunarLander). gamma, n_envs,
# n_timesteps and env_kwargs are MADDQN's tuned ones (ddqn.yml): the same robot transitions per run.
# RL-Zoo format, read with yaml.safe_load.
RanchPatrol-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0  # tuned (docs/tuning/ctde.md, setting T3)
  vf_coef: 0.5
  max_grad_norm: 0.5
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
RanchInterception-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0  # tuned (docs/tuning/ctde.md, setting T3)
  vf_coef: 0.5
  max_grad_norm: 0.5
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
RanchHerding-v0:
  n_timesteps: 300000
  n_envs: 4
  policy: MultiInputPolicy
  learning_rate: 0.0006  # tuned (docs/tuning/ctde.md, setting T1)
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.97
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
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
