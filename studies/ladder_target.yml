# The hint ladder study (studies/coordination_ladder.py): a compare preset, run with
# `sb3-ranch compare --preset studies/ladder_target.yml --out results/ladder_target --jobs 2`.
# Seeds 200-204 are report seeds (tuning used seed 100); the hyperparameters are the shipped files'.
name: ladder-target
description: MADDQN and IDDQN at role_hints=target (scripted joint assignment), the tuned files' settings, 5 seeds, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: target
  reward_mode: shaped   # at a hinted level: the role-target potential and role events
hyperparameters:   # the files' entity-slot input encoding undone: a hinted level observes no entity slots
  "*": {policy_kwargs: {features_extractor: null}}
