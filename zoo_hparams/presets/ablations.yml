# Ablation preset: IDDQN against itself with each of its mechanisms changed alone, at the standard
# preset's report seeds (200-204) and budget (300k timesteps, tuned files):
# `sb3-ranch compare --preset ablations --out results/ablations --jobs 2`. The rows are in
# sb3_ranch/experiments/algorithms.py: a use_* switch or adaptive_target_update off, or one of IDDQN's two
# default repairs undone (IDDQN-value-eviction: eq. (5) instead of FIFO; IDDQN-admit-from-start: eq. (4)
# from the first flush, the paper's).
# 8 rows x 3 tasks x 5 seeds = 120 runs: about 4.5 hours on the 2-core CPU with --jobs 2 (3.5-4.9
# CPU-min per run on patrol; a rerun resumes).
# Buffer 1e5 (the paper's size) instead of the files' 2e5, so that the ER is full for most of the run and
# what acts only then (eq. (4) admission under IDDQN's default, eviction) acts: admitting everything
# until it is full the ER fills at 100k of the 300k timesteps (IDDQN-admit-from-start, at 0.7, at
# ~143k); with 2e5 it would fill at 200k-286k. The TS-buffer variants (IDDQN-thinning, -unbiased,
# -diversified) are rows of variants.yml, at this budget and buffer.
name: ablations
description: IDDQN and its seven one-mechanism ablations, 5 report seeds, 300k timesteps per run (tuned files)
algorithms: [IDDQN, IDDQN-no-ts-staging, IDDQN-no-value-admission, IDDQN-value-eviction,
             IDDQN-admit-from-start, IDDQN-no-balanced-sampling, IDDQN-no-refresh, IDDQN-no-adaptive-target]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000          # learning curve: 7 points (0, 50k, ..., 300k) of 5 greedy episodes each
curve_episodes: 5
hyperparameters:
  "*":
    buffer_size: 100000
