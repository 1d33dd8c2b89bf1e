# SB3 TD3 on the continuous-action ranch envs, row ISTD3 (independent shared-parameter TD3: one actor and
# twin critics shared by all robots, each seeing one robot's observation; the paper's centralised-critic
# MATD3 is matd3.yml).
# RL-Zoo format, keyed by gymnasium ids (sb3_ranch/tasks.py). Read by
# sb3_ranch/experiments/hparams.py with yaml.safe_load: no Python expressions anywhere.
#
# Shared values and env kwargs: each task's, tuned on MADDQN (n_envs, lr, buffer, learning_starts, batch,
# gamma, train_freq, gradient_steps, net, decision interval, observation extras, shaped reward), with
# Polyak tau 0.01 every step (TD3 has no hard target interval). TD3's own values got their own tuning budget
# (docs/tuning/istd3.md: 5 runs per task at 250k timesteps, the standard preset's budget then, fewer than MADDQN's 7-9):
# exploration noise_std 0.2 (adopted: 100 / 100 / 95 % greedy success on seed 0 against 95 / 80 / 90 % with
# the paper's 0.632), policy_delay 2 and target_policy_noise 0.1 from the paper ("TN update interval 2",
# "noise variance of the target action 0.01" -> sqrt = 0.1; TD3's own 0.2 with tau 0.005 was worse). The
# paper's "initial exploration variance 0.4" -> noise_std 0.632 stays selectable: the `paper` preset sets it.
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
    common_reward: true  # every robot learns from the team's summed reward (docs/environments.md)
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
