# Tuning of the centralised-training rows (docs/tuning/ctde.md): setting T2, each row's usual first
# alternative: the value-decomposition rows copy the target whole every 200 joint transitions (50 vector
# steps, 400 gradient steps; a hard update as EPyMARL's, instead of Polyak 0.01 every vector step), MATD3
# explores with half the noise, the PPO rows run 5 epochs per rollout.
# sb3-ranch compare --preset studies/ctde_tuning/T2.yml --out results/ctde_tuning/T2 --jobs 2
# Each task at its file's level; the record ran the files' levels of the tuning: patrol `local`,
# interception `direction`, herding `target`.
name: ctde-tuning-T2
description: CTDE rows, hard target copy / noise 0.1 / 5 epochs, tuning seed 100, 150k timesteps
algorithms: [VDN, QMIX, MATD3, IPPO, MAPPO]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 150000     # robot transitions (the joint rows run the same game steps: 50,000 joint transitions)
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
hyperparameters:
  VDN: {tau: 1.0, target_update_interval: 200}
  QMIX: {tau: 1.0, target_update_interval: 200}
  MATD3: {noise_std: 0.1}
  IPPO: {n_epochs: 5}
  MAPPO: {n_epochs: 5}
