# Quick preset: the README's main job. IDDQN and its baseline MADDQN on the three tasks, 2 seeds, with the
# shipped hyperparameter files at a short budget (their own: 300k / 600k / 300k timesteps), beside the scripted
# rows: Greedy and Claim read each robot's observation at role_hints="none" (no coordination, a
# decentralised coordination rule), Heuristic the true state. The files' level is `none` on every task (no
# hint; the network reads each slot's range and bearing; patrol's and interception's shaping potential is each
# robot's own share of the team's cover; interception's robots learn from the team's summed reward, with
# batch 256 and a 600k budget); quick trains a third of each file's budget.
# `sb3-ranch compare --preset quick --out results/quick --jobs 2`; its figures: README, results_record/quick.json.
name: quick
description: IDDQN and MADDQN on the three tasks, 2 seeds, a third of the files' budgets (100k / 200k / 100k timesteps) beside Greedy, Claim and Heuristic
algorithms: [IDDQN, MADDQN, Greedy, Claim, Heuristic]
tasks: [patrol, interception, herding]
seeds: 2
n_timesteps: {patrol: 100000, interception: 200000, herding: 100000}  # a third of the files'
eval_episodes: 10
eval_freq: 10000          # learning curve: every 10k (11 points to 100k, 21 to 200k), 5 greedy episodes each
curve_episodes: 5
