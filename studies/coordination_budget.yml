# Coordination lever "longer budgets" at role_hints=local (docs/tuning/coordination.md): the tasks whose
# learning curves still rise at 300k, five times the budget (exploration keeps its fraction of the run). A
# shared setting, so tuned on MADDQN alone (as every shared setting).
# sb3-ranch compare --preset studies/coordination_budget.yml --out results/coordination_budget --jobs 2
name: coordination-budget
description: MADDQN at role_hints=local, interception and herding, tuning seed 100, 1.5M timesteps
algorithms: [MADDQN]
tasks: [interception, herding]
seeds: [100]            # tuning seed: never a reported seed
n_timesteps: 1500000
eval_episodes: 20
eval_freq: 250000
curve_episodes: 5
env_kwargs:
  role_hints: local
  obs_role_target: false
  obs_role_direction: false
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:   # the files' input encoding undone: these runs read the raw slots
  "*": {policy_kwargs: {features_extractor: null}}
