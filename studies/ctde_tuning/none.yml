# A lever at role_hints=none (docs/tuning/coordination.md, "Levers at none"): the value-decomposition rows,
# trained on the team reward, with their shipped files and only the level changed, on tuning seed 100.
# sb3-ranch compare --preset studies/ctde_tuning/none.yml --out results/ctde_tuning/none --jobs 2
name: ctde-none
description: VDN and QMIX at role_hints=none, the shipped files, tuning seed 100, 300k timesteps
algorithms: [VDN, QMIX]
tasks: [patrol, interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 300000     # robot transitions (100,000 joint transitions)
eval_episodes: 20
eval_freq: 50000
curve_episodes: 3
env_kwargs:
  role_hints: none
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:   # the files' input encoding undone: these runs read the raw slots
  "*": {policy_kwargs: {features_extractor: null}}
