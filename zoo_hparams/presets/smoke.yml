# Smoke preset: the whole comparison grid end to end in well under 3 minutes on a 2-core CPU
# (`sb3-ranch compare --preset smoke --out results/smoke --jobs 2`). It exercises every row, task, metric,
# statistic and figure; its budgets are far too small for anything to learn, so its numbers mean nothing.
# Hyperparameters come from zoo_hparams/<algo>.yml; only what a tiny budget needs is overridden here.
name: smoke
description: every row and task, 2 seeds, tiny budgets (a pipeline check, not a result)
algorithms: [IDDQN, MADDQN, MATD3, ISTD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 2
n_timesteps: 450          # SB3 timesteps = robot transitions: 150 env steps of 3 robots
eval_episodes: 2
eval_freq: 225
curve_episodes: 1
env_kwargs:
  max_cycles: 50
hyperparameters:
  "*":
    n_envs: 1             # one game of 3 robots, one gradient step per env step: tiny and exact budgets
    train_freq: 1
    gradient_steps: 1
    learning_starts: 150
  MATD3:                  # joint transitions: the same 50 game steps (its 450 timesteps become 150)
    learning_starts: 50
