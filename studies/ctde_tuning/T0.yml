# Tuning of the centralised-training rows (docs/tuning/ctde.md): setting T0, the shipped files unchanged.
# sb3-ranch compare --preset studies/ctde_tuning/T0.yml --out results/ctde_tuning/T0 --jobs 2
# Each task at its file's level; the record ran the files' levels of the tuning: patrol `local`,
# interception `direction`, herding `target`.
name: ctde-tuning-T0
description: CTDE rows, the shipped (untuned) files, tuning seed 100, 150k timesteps
algorithms: [VDN, QMIX, MATD3, IPPO, MAPPO]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 150000     # robot transitions (the joint rows run the same game steps: 50,000 joint transitions)
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
