# The default command on report seeds, for the tasks whose default level is a hinted one (interception:
# `direction`, herding: `target`; patrol's default `local` is the ladder_local grid): MADDQN and IDDQN with
# the shipped files unchanged (no env_kwargs here), 5 report seeds (tuning used seeds 100-101), the files'
# 300k timesteps. `sb3-ranch compare --preset studies/default_levels.yml --out results/default_levels --jobs 2`
name: default-levels
description: MADDQN and IDDQN at the files' default levels (interception direction, herding target), 5 report seeds, 300k timesteps
algorithms: [MADDQN, IDDQN]
tasks: [interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
