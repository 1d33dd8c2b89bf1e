# The `standard` preset's rows that no other grid has run on the report seeds: the preset cut to MADQN,
# PER-DDQN, ISTD3 and the true-state Heuristic, every task at its file's level and budget (equal run specs, so
# its runs are the preset's: a `results/standard` folder serves both). The other rows' runs are recorded by
# the grids named in studies/standard_record.py, which assembles the preset's tables from them.
# 3 learner rows x 3 tasks x 5 seeds = 45 runs at 3-15 CPU-min each (about 5 CPU-h; a rerun resumes):
# `sb3-ranch compare --preset studies/standard_rest.yml --out results/standard --jobs 2`
name: standard-rest
description: MADQN, PER-DDQN, ISTD3 and the Heuristic at the files' levels and budgets, 5 report seeds
algorithms: [MADQN, PER-DDQN, ISTD3, Heuristic]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: {patrol: 300000, interception: 600000, herding: 300000}  # the files' budgets
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
