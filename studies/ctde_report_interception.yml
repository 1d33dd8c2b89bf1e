# Centralised-training rows on interception at the files' level (role_hints none, the range-and-bearing
# input, the difference-reward potential; IPPO also the team's summed reward, which MAPPO, VDN and QMIX
# train on by construction;
# no env_kwargs here) and the DQN rows' budget, 600k robot transitions for every row (the joint-transition
# row VDN trains the same 200k game steps), 5 report seeds, beside the scripted Greedy and Claim. IDDQN and
# MADDQN on the same seeds and budget: studies/interception_common_reward_600k.yml.
# docs/experiments.md, "Five seeds of the default command".
# `sb3-ranch compare --preset studies/ctde_report_interception.yml --out results/ctde_report_interception --jobs 2`
name: ctde-report-interception
description: VDN, QMIX, IPPO, MAPPO, MATD3 and the scripted Greedy and Claim on interception at the files' level, 5 report seeds, 600k timesteps
algorithms: [VDN, QMIX, IPPO, MAPPO, MATD3, Greedy, Claim]
tasks: [interception]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 600000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
