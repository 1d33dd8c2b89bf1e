# Variants preset: IDDQN beside the variants of its TS buffer that keep the paper's idea without its
# bias (each on top of IDDQN's mechanism defaults, so admission variants act once the ER is full), and
# the two baselines they must beat, at the ablations preset's budget and buffer:
# `sb3-ranch compare --preset variants --out results/variants --jobs 2` (a rerun resumes).
# Rows (sb3_ranch/experiments/algorithms.py, docs/replay_buffer.md "Variants"):
#   IDDQN-thinning      unbiased thinning admission, pi_i = clip(c y_i, pi_min, 1), sum pi = 0.7 K
#   IDDQN-unbiased      thinning + importance weights (1/pi of admission and eq. (6) sampling in the loss)
#   IDDQN-diversified   selection counts m_i that lower an item's sampling weight
#   IDDQN-no-value-admission (variant (b)) is a row of the ablations preset.
# Buffer 1e5 for every row (the ablations preset's size), so IDDQN's runs are the same runs as there
# (equal specs: copy results/ablations/runs/*/IDDQN into the out folder to reuse them) and the uniform and
# PER rows fill their buffer at 100k of the 300k timesteps.
# 6 rows x 3 tasks x 5 seeds = 90 runs, 75 without IDDQN's: ~4.5 CPU-h, ~2.3 h wall with --jobs 2
# (3-4 CPU-min per run).
name: variants
description: IDDQN, its three unbiased TS-buffer variants, MADDQN and PER-DDQN, 5 report seeds, 300k timesteps (buffer 1e5)
algorithms: [IDDQN, IDDQN-thinning, IDDQN-unbiased, IDDQN-diversified, MADDQN, PER-DDQN]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000          # learning curve: 7 points (0, 50k, ..., 300k) of 5 greedy episodes each
curve_episodes: 5
hyperparameters:
  "*":
    buffer_size: 100000
