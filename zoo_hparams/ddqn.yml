# sb3_ranch DDQN (Double DQN, eq. (7), uniform replay): the paper's MADDQN baseline under parameter
# sharing (one Q-network shared by all robots).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/registration.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere,
# policy_kwargs is a mapping, unknown keys are errors.
#
# Paper values (shared by all compared algorithms): gamma 0.9, batch 128, learning rate 0.006,
# "TN learning rate" 0.01 -> tau, "TN update interval" 2 -> target_update_interval, hidden layers
# 32 x 32, buffer 1e5, 3 robots. Not given by the paper: learning_starts, train_freq, exploration
# schedule (SB3-style choices below). n_timesteps is a small default; presets and -n override it.
# One vec-env step of a ranch env is n_envs x n_robots SB3 timesteps.
RanchPatrol-v0: &ddqn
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
  policy_kwargs:
    net_arch: [32, 32]
  env_kwargs:
    n_robots: 3
RanchInterception-v0:
  <<: *ddqn
RanchHerding-v0:
  <<: *ddqn
