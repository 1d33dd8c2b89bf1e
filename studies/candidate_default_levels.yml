# The default command on report seeds for IDDQN with the standard suite's choice of mechanism options,
# written out as the row `IDDQN-admit-when-full-fifo-eviction` (`admit_all_until_full`, FIFO eviction;
# docs/replay_buffer.md, "The standard suite"; since then IDDQN's own defaults, so today the row resolves
# to the same settings as IDDQN): each task at its file's level and budget (patrol and herding 300k
# timesteps, interception 600k), 5 report seeds (the files were tuned on seeds 100-104). The record is
# results_record/candidate_default_levels.json; MADDQN's runs beside it: docs/experiments.md, "Five seeds
# of the default command".
# `sb3-ranch compare --preset studies/candidate_default_levels.yml --out results/candidate --jobs 2`
name: candidate-default-levels
description: IDDQN-admit-when-full-fifo-eviction at the files' levels and budgets, 5 report seeds
algorithms: [IDDQN-admit-when-full-fifo-eviction]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: {patrol: 300000, interception: 600000, herding: 300000}
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
