# Ablation preset: IDDQN against itself with each improvement switched off alone, at the standard
# preset's report seeds (200-204) and budget (300k timesteps, tuned files):
# `sb3-ranch compare --preset ablations --out results/ablations --jobs 2`. The switches
# are in sb3_ranch/experiments/algorithms.py (replay_buffer_kwargs use_* and adaptive_target_update).
# 7 rows x 3 tasks x 5 seeds = 105 runs: about 3 hours on the 2-core CPU with --jobs 2 (IDDQN
# runs take 3-4 CPU-min each; a rerun resumes).
# Buffer 1e5 (the paper's size) instead of the files' 2e5, so that eq. (5) eviction acts: with admission
# 0.7 the ER fills at ~143k of the 300k timesteps and eq. (5) then picks what is overwritten;
# IDDQN-no-value-admission fills at 100k. With 2e5 IDDQN's ER would fill only at ~286k, so eviction
# would act in the last 5 % of the run and IDDQN-no-value-eviction would be nearly the same run as IDDQN. The TS-buffer variants (IDDQN-thinning,
# -unbiased, -diversified) are rows of variants.yml, at this budget and buffer.
name: ablations
description: IDDQN and its six one-switch-off ablations, 5 report seeds, 300k timesteps per run (tuned files)
algorithms: [IDDQN, IDDQN-no-ts-staging, IDDQN-no-value-admission, IDDQN-no-value-eviction,
             IDDQN-no-balanced-sampling, IDDQN-no-refresh, IDDQN-no-adaptive-target]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000          # learning curve: 7 points (0, 50k, ..., 300k) of 5 greedy episodes each
curve_episodes: 5
hyperparameters:
  "*":
    buffer_size: 100000
