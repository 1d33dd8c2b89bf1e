# Ablation preset: IDDQN against itself with each improvement switched off alone, at the standard
# preset's budget (`sb3-ranch compare --preset ablations --out results/ablations --jobs 2`). The switches
# are in sb3_ranch/experiments/algorithms.py (replay_buffer_kwargs use_* and adaptive_target_update).
# 7 rows x 3 tasks x 5 seeds = 105 runs: about 2 hours on the 2-core CPU with --jobs 2 (docs/experiments.md).
name: ablations
description: IDDQN and its six one-switch-off ablations, 5 seeds, 50 training episodes of 500 steps per run
algorithms: [IDDQN, IDDQN-no-ts-staging, IDDQN-no-value-admission, IDDQN-no-value-eviction,
             IDDQN-no-balanced-sampling, IDDQN-no-refresh, IDDQN-no-adaptive-target]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 75000
eval_episodes: 20
eval_freq: 15000
curve_episodes: 3
