# The centralised-training rows against the independent learners on report seeds: the `standard` preset cut
# to IDDQN, MADDQN, the five CTDE rows and the scripted Greedy and Claim, every row with its shipped file at
# the file's level (no env_kwargs here). Equal run specs, so its runs are the `standard` preset's: a
# `results/standard` folder serves both. docs/tuning/ctde.md, "The chosen settings on the report seeds".
# Patrol and herding only: interception's runs at its current level and budget are
# studies/interception_common_reward_600k.yml and studies/ctde_report_interception.yml; the record
# results_record/ctde_report.json also holds the interception runs of the files' previous level `direction`
# (300k timesteps), which this preset ran until the files moved.
# `sb3-ranch compare --preset studies/ctde_report.yml --out results/standard --jobs 2`
name: ctde-report
description: IDDQN, MADDQN, VDN, QMIX, MATD3, IPPO, MAPPO and the scripted Greedy and Claim at the files' levels, 5 report seeds, 300k timesteps
algorithms: [IDDQN, MADDQN, VDN, QMIX, MATD3, IPPO, MAPPO, Greedy, Claim]
tasks: [patrol, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
