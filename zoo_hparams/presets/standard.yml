# Standard preset: the full comparison (the paper's four rows, PER-DDQN and the heuristic) with 5 seeds,
# sized for about 1.5-2 hours on this project's 2-core CPU with --jobs 2
# (`sb3-ranch compare --preset standard --out results/standard --jobs 2`); docs/experiments.md gives the
# estimate (from the measured CPU time per timestep) and the results. Episodes keep the paper's 500 steps;
# the budget is 50 training episodes per run (the paper's is 10^4: see the paper preset). The IDDQN
# ablations at the same budget: ablations.yml.
name: standard
description: full comparison, 5 seeds, 50 training episodes of 500 steps per run
algorithms: [IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 75000        # 50 episodes x 500 steps x 3 robots
eval_episodes: 20
eval_freq: 15000
curve_episodes: 3
