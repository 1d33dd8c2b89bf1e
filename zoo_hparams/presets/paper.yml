# Paper preset: the paper's budget, 10^4 training episodes of 500 steps with 3 robots per run
# (10^4 x 500 x 3 = 1.5e7 SB3 timesteps), its hyperparameters (gamma 0.9, batch 128, lr 0.006, tau 0.01,
# target interval 2, 32x32, buffer 1e5; set below on top of the tuned zoo_hparams/<algo>.yml) and its
# literal env: eq. (8)-(10) rewards, one decision per 0.2 s step, no robot index or role observation
# (the same values as PAPER_DQN_SETTINGS in sb3_ranch/experiments/algorithms.py).
# The paper gives no seed count; 5 seeds make its Wilcoxon test able to reach p < 0.01.
# Far beyond one small machine: run it on a Ray cluster (`--backend ray --address ...`); see
# docs/experiments.md for the measured time per timestep and the extrapolation.
name: paper
description: the paper's budget (10^4 episodes x 500 steps x 3 robots per run), 5 seeds
algorithms: [IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 15000000
eval_episodes: 100
eval_freq: 300000         # every 200 training episodes
curve_episodes: 5
checkpoint_freq: 1500000
env_kwargs:
  max_cycles: 500
  decision_interval: 1
  obs_agent_id: false
  obs_role_target: false
  obs_role_direction: false
  reward_mode: paper
hyperparameters:
  "*": &paper
    n_envs: 1
    learning_rate: 0.006
    buffer_size: 100000
    learning_starts: 1000
    batch_size: 128
    tau: 0.01
    gamma: 0.9
    train_freq: 1
    gradient_steps: 1
    policy_kwargs: {net_arch: [32, 32]}
  iddqn: &paper_dqn
    <<: *paper
    target_update_interval: 2
    exploration_fraction: 0.2
    exploration_initial_eps: 1.0
    exploration_final_eps: 0.05
  maddqn: *paper_dqn
  madqn: *paper_dqn
  per-ddqn: *paper_dqn
  matd3:  # TD3's own values as the paper gives them (td3.yml's tuned noise_std is 0.2)
    <<: *paper
    policy_delay: 2
    target_policy_noise: 0.1
    noise_std: 0.632
