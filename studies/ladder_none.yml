# The hint ladder study (studies/coordination_ladder.py): a compare preset, run with
# `sb3-ranch compare --preset studies/ladder_none.yml --out results/ladder_none --jobs 2`.
# Seeds 200-204 are report seeds (tuning used seed 100); the hyperparameters are the shipped files'.
name: ladder-none
description: MADDQN and IDDQN at role_hints=none (raw entities) beside the scripted rows that read the same observation, the tuned files' settings, 5 seeds, 300k timesteps
algorithms: [MADDQN, IDDQN, Greedy, Claim, Heuristic]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
env_kwargs:
  role_hints: none
  obs_role_target: false
  obs_role_direction: false
  reward_mode: shaped   # the team's cover potential (the files' patrol entry now uses difference)
hyperparameters:   # the files' input encoding undone: these runs read the raw slots
  "*": {policy_kwargs: {features_extractor: null}}
