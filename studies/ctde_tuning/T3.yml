# Tuning of the centralised-training rows (docs/tuning/ctde.md): setting T3, each row's second alternative:
# longer exploration for the value-decomposition rows, TD3's own target settings for MATD3, no entropy
# bonus for the PPO rows.
# sb3-ranch compare --preset studies/ctde_tuning/T3.yml --out results/ctde_tuning/T3 --jobs 2
# Each task at its file's level; the record ran the files' levels of the tuning: patrol `local`,
# interception `direction`, herding `target`.
name: ctde-tuning-T3
description: CTDE rows, exploration 0.5 / TD3 target defaults / no entropy bonus, tuning seed 100, 150k timesteps
algorithms: [VDN, QMIX, MATD3, IPPO, MAPPO]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 150000     # robot transitions (the joint rows run the same game steps: 50,000 joint transitions)
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
hyperparameters:
  VDN: {exploration_fraction: 0.5}
  QMIX: {exploration_fraction: 0.5}
  MATD3: {tau: 0.005, target_policy_noise: 0.2}
  IPPO: {ent_coef: 0.0}
  MAPPO: {ent_coef: 0.0}
