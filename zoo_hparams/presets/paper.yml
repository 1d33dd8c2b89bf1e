# Paper preset: the paper's budget, 10^4 training episodes of 500 steps with 3 robots per run
# (10^4 x 500 x 3 = 1.5e7 SB3 timesteps), its hyperparameters and its literal env (paper_settings: every
# row starts from sb3_ranch/experiments/paper.py's settings, by its class, on top of the tuned
# zoo_hparams/<algo>.yml; `sb3-ranch train --algo IDDQN --task patrol --preset paper --print-config`
# shows every value and where it comes from).
# The paper gives no seed count; 5 seeds make its Wilcoxon test able to reach p < 0.01.
# Far beyond one small machine: run it on a Ray cluster (`--backend ray --address ...`); see
# docs/experiments.md for the measured time per timestep and the extrapolation.
name: paper
description: the paper's budget (10^4 episodes x 500 steps x 3 robots per run), 5 seeds
algorithms: [IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic]
tasks: [patrol, interception, herding]
seeds: 5
n_timesteps: 15000000
eval_episodes: 100
eval_freq: 300000         # every 200 training episodes
curve_episodes: 5
checkpoint_freq: 1500000
paper_settings: true
env_kwargs:
  max_cycles: 500
