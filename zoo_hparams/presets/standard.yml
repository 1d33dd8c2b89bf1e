# Standard preset: the full comparison (the paper's four rows, PER-DDQN and the heuristic) with 5 seeds at a
# budget where the rows learn: the tuned hyperparameter files of zoo_hparams/ (decision interval, observation
# extras, shaped rewards; tuned on MADDQN) at 250k SB3 timesteps per run, about 0.8 of the files' own
# defaults (300k-350k, ~5 CPU-min per run). Estimated from the measured ~1 000 timesteps per CPU-second of
# the DQN rows at these settings: 75 learner runs x ~4 CPU-min / 2 cores ~ 2.5 h wall with --jobs 2
# (`sb3-ranch compare --preset standard --out results/standard --jobs 2`; a rerun resumes).
# docs/experiments.md has the results and the previous definition (50 episodes at the paper's settings).
# The IDDQN ablations at the same budget: ablations.yml.
name: standard
description: full comparison, 5 seeds, 250k timesteps per run with the tuned hyperparameter files
algorithms: [IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 250000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
