# Standard preset: the full comparison. The paper's rows (IDDQN, MADDQN, MADQN, the centralised-critic MATD3),
# the other independent learners (PER-DDQN, ISTD3), the centralised-training rows (VDN, QMIX, MAPPO) and the
# on-policy IPPO, beside the scripted rows (Greedy, Claim: the robot's own observation at role_hints="none";
# Heuristic: the true state). Every learner runs its hyperparameter file (zoo_hparams/; the DQN family's
# shared values tuned on MADDQN, ISTD3's on itself, the CTDE rows' on their own equal budget,
# docs/tuning/ctde.md) at the files' levels (every task `none`, no hint) and budgets (patrol and herding 300k
# robot transitions, interception 600k; the joint rows the same game steps), on the report seeds 200-204
# (tuning used seeds 100-104). Its recorded runs were trained by smaller grids with equal run specs
# (studies/ctde_report.yml, ctde_report_interception.yml, standard_rest.yml) or equal resolved inputs
# (interception_common_reward_600k.yml names the level's env kwargs; candidate_default_levels.yml writes
# IDDQN's mechanism defaults out under another row name); studies/standard_record.py names the source of
# each row and task and builds the preset's tables from the records (docs/experiments.md, "The `standard`
# preset").
# 10 learner rows x 3 tasks x 5 seeds = 150 runs at 2-12 CPU-min each (about 11 CPU-h; a rerun resumes):
# `sb3-ranch compare --preset standard --out results/standard --jobs 2`.
# The IDDQN ablations and variants run on the same seeds at 300k timesteps: ablations.yml, variants.yml.
name: standard
description: full comparison, 5 report seeds, the files' budgets (300k / 600k / 300k timesteps) and levels, independent, centralised-training and scripted rows
algorithms: [IDDQN, MADDQN, MADQN, PER-DDQN, ISTD3, MATD3, VDN, QMIX, IPPO, MAPPO, Greedy, Claim, Heuristic]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: {patrol: 300000, interception: 600000, herding: 300000}  # the files' budgets
eval_episodes: 20
eval_freq: 50000          # learning curve: every 50k (7 points to 300k, 13 to 600k), 5 greedy episodes each
curve_episodes: 5
