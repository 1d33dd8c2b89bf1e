# Quick preset: the README's main job. IDDQN and its baseline MADDQN on the three tasks, 2 seeds, with the
# shipped hyperparameter files at a short budget (their own budgets are 300k timesteps), beside the scripted
# rows: Greedy and Claim read each robot's observation at role_hints="none" (no coordination, a
# decentralised coordination rule), Heuristic the true state. The files' levels: patrol and herding `none`
# (no hint; the network reads each slot's range and bearing; patrol's shaping potential is each robot's own
# share of the team's cover) and interception `direction` (the scripted role target and direction in the
# observation).
# `sb3-ranch compare --preset quick --out results/quick --jobs 2`; its figures: README, results_record/quick.json.
name: quick
description: IDDQN and MADDQN on the three tasks, 2 seeds, 100k timesteps per run (shipped files) beside Greedy, Claim and Heuristic
algorithms: [IDDQN, MADDQN, Greedy, Claim, Heuristic]
tasks: [patrol, interception, herding]
seeds: 2
n_timesteps: 100000
eval_episodes: 10
eval_freq: 10000          # learning curve: 11 points (0, 10k, ..., 100k) of 5 greedy episodes each
curve_episodes: 5
