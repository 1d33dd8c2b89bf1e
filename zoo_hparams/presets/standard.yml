# Standard preset: the full comparison (the paper's four rows with the centralised MATD3, ISTD3, PER-DDQN and
# the heuristic) with 5 seeds at a common budget where the rows learn: the hyperparameter files of
# zoo_hparams/ (decision interval, observation extras, shaped reward; shared values tuned on MADDQN, TD3's
# own on ISTD3; matd3.yml untuned) at 250k SB3 timesteps per run (MATD3: 83333 joint transitions, the same
# game steps; the files' own budgets are 200k-300k). Measured (docs/experiments.md): 2.1-3.8
# CPU-min per learner run, the DQN rows 153 CPU-min in all, ~2 h 10 min wall with --jobs 2, ISTD3's 15 runs
# 47 CPU-min more; MATD3 not yet run
# (`sb3-ranch compare --preset standard --out results/standard --jobs 2`; a rerun resumes).
# docs/experiments.md has the results and the previous definition (50 episodes at the paper's settings).
# The IDDQN ablations at the same budget: ablations.yml.
name: standard
description: full comparison, 5 seeds, 250k timesteps per run with the tuned hyperparameter files
algorithms: [IDDQN, MADDQN, MATD3, ISTD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 250000
eval_episodes: 20
eval_freq: 25000          # learning curve: 11 points (0, 25k, ..., 250k) of 5 greedy episodes each
curve_episodes: 5
