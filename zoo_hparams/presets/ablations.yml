# Ablation preset: IDDQN against itself with each improvement switched off alone, at the standard
# preset's budget (250k timesteps, tuned files):
# `sb3-ranch compare --preset ablations --out results/ablations --jobs 2`. The switches
# are in sb3_ranch/experiments/algorithms.py (replay_buffer_kwargs use_* and adaptive_target_update).
# 7 rows x 3 tasks x 5 seeds = 105 runs: about 3.5 hours on the 2-core CPU with --jobs 2 (a rerun resumes).
# Known limit (issue 9): 250k x admission 0.7 = 175k transitions < buffer_size 200k, so the buffer never
# fills and IDDQN-no-value-eviction is the same run as IDDQN at this budget.
name: ablations
description: IDDQN and its six one-switch-off ablations, 5 seeds, 250k timesteps per run (tuned files)
algorithms: [IDDQN, IDDQN-no-ts-staging, IDDQN-no-value-admission, IDDQN-no-value-eviction,
             IDDQN-no-balanced-sampling, IDDQN-no-refresh, IDDQN-no-adaptive-target]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 250000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
