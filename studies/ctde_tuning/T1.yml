# Tuning of the centralised-training rows (docs/tuning/ctde.md): setting T1, a larger learning rate: 2e-3 for
# the value-based rows (twice their files' 1e-3 on interception and herding, four times patrol's 5e-4; a
# preset sets one value for every task), twice the PPO files' 3e-4.
# sb3-ranch compare --preset studies/ctde_tuning/T1.yml --out results/ctde_tuning/T1 --jobs 2
# Each task at its file's level; the record ran the files' levels of the tuning: patrol `local`,
# interception `direction`, herding `target`.
name: ctde-tuning-T1
description: CTDE rows, learning rate 2e-3 (value-based) / 6e-4 (PPO), tuning seed 100, 150k timesteps
algorithms: [VDN, QMIX, MATD3, IPPO, MAPPO]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 150000     # robot transitions (the joint rows run the same game steps: 50,000 joint transitions)
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
hyperparameters:
  VDN: {learning_rate: 0.002}
  QMIX: {learning_rate: 0.002}
  MATD3: {learning_rate: 0.002}
  IPPO: {learning_rate: 0.0006}
  MAPPO: {learning_rate: 0.0006}
