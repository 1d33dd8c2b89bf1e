# The default command on report seeds: MADDQN, IDDQN and IDDQN with the standard suite's tuning-seed
# choice of mechanism options, with the shipped files unchanged (no env_kwargs here, so each task runs at
# its file's level; the record, results_record/default_levels.json, ran the files of e17c238: patrol `local`,
# interception `direction`, herding `target`), 5 report seeds (tuning used seeds 100-101), the files' 300k
# timesteps. docs/experiments.md, "Five seeds of the default command".
# `sb3-ranch compare --preset studies/default_levels.yml --out results/default_levels --jobs 2`
name: default-levels
description: MADDQN, IDDQN and IDDQN-admit-when-full-fifo-eviction at the files' default levels, 5 report seeds, 300k timesteps
algorithms: [MADDQN, IDDQN, IDDQN-admit-when-full-fifo-eviction]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
