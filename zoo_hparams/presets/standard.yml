# Standard preset: the full comparison (paper rows, PER-DDQN, heuristic, IDDQN ablations) with 5 seeds,
# sized for about 2 hours on this project's 2-core CPU with --jobs 2
# (`sb3-ranch compare --preset standard --out results/standard --jobs 2`); docs/experiments.md gives the
# measured time and results. Episodes keep the paper's 500 steps; the budget is 60 episodes per run.
name: standard
description: full comparison, 5 seeds, 60 training episodes of 500 steps per run
algorithms: [IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 90000        # 60 episodes x 500 steps x 3 robots
eval_episodes: 20
eval_freq: 15000
curve_episodes: 3
