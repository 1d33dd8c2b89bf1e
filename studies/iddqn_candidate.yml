# IDDQN with the standard suite's tuning-seed choice of mechanism options (docs/replay_buffer.md, "The
# standard suite"): eq. (4) admission only once the ER is full and FIFO eviction, everything else the
# shipped iddqn.yml; the files' default levels, 5 report seeds (the same as ladder_local's patrol rows and
# default_levels.yml's), 300k timesteps.
# `sb3-ranch compare --preset studies/iddqn_candidate.yml --out results/iddqn_candidate --jobs 2`
name: iddqn-candidate
description: IDDQN with admit_all_until_full and FIFO eviction at the files' default levels, 5 report seeds, 300k timesteps
algorithms: [IDDQN]
tasks: [patrol, interception, herding]
seeds: [200, 201, 202, 203, 204]
n_timesteps: 300000
eval_episodes: 20
eval_freq: 50000
curve_episodes: 5
hyperparameters:
  IDDQN:
    replay_buffer_kwargs: {admit_all_until_full: true, use_value_eviction: false}
