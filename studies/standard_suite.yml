# The standard suite: SB3 DQN, DDQN, PER-DDQN, IDDQN and its variants on classic-control tasks with the
# users' own values, rl_zoo3's tuned `hyperparams/dqn.yml` entry of each task (read from the installed
# rl_zoo3 package by studies/standard_suite.py, never copied here). Every row is that entry, with SB3
# DQN's defaults for the general hyperparameters it leaves out (tau 1), plus the row's overrides, so
# only the mechanisms differ between the rows. `IDDQN-class-tau` is the naive drop-in instead: IDDQN's
# own class default tau 0.01 (the paper's), everything else as IDDQN.
#   python studies/standard_suite.py --seed-set tuning --out results/suite      (resumes; prints the table)
#   python studies/standard_suite.py --seed-set report --rows DDQN IDDQN --tasks CartPole-v1
tasks:
  CartPole-v1: {threshold: 475, eval_freq: 5000}
  MountainCar-v0: {threshold: -110, eval_freq: 10000}
  LunarLander-v3: {threshold: 200, eval_freq: 10000}  # needs Box2D: pip install -e ".[box2d]"
default_tasks: [CartPole-v1, MountainCar-v0]
# tuning seeds choose configurations; report seeds, never used for a choice, confirm them
seed_sets:
  tuning: [100, 101, 102, 103, 104]
  report: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
eval_episodes: 20   # greedy episodes after training, env seeds 1_000_000 + 1000 * seed + episode
curve_episodes: 5   # greedy episodes per learning-curve point (timesteps to threshold)
reference_row: DDQN
rows:
  DQN: {algo: DQN}
  DDQN: {algo: DDQN}
  DDQN-tau0.01: {algo: DDQN, tau: 0.01}  # DDQN at IDDQN's class default tau: the target's share of a drop-in's loss
  PER-DDQN: {algo: DDQN, replay_buffer_class: PrioritizedReplayBuffer}
  # IDDQN's class defaults: eq. (4) admission once the ER is full, FIFO eviction (the suite's choice)
  IDDQN: {algo: IDDQN}
  IDDQN-class-tau: {algo: IDDQN, tau: 0.01}
  # the paper's mechanisms, every option that differs from the class written out: eq. (4) admission from
  # the first flush, eq. (5) eviction; the base of every row below (a YAML merge key, so one source)
  IDDQN-paper-mechanisms:
    algo: IDDQN
    adaptive_target_update: true
    replay_buffer_kwargs: &paper {admission_mode: eq4, admit_all_until_full: false, use_ts_staging: true,
      use_value_admission: true, use_value_eviction: true, use_balanced_sampling: true, use_refresh: true,
      importance_sampling: false}
  IDDQN-paper-mechanisms-class-tau: {algo: IDDQN, tau: 0.01, replay_buffer_kwargs: *paper}
  # the paper's mechanisms, one switched off at a time
  IDDQN-no-ts-staging: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, use_ts_staging: false}}
  IDDQN-no-value-admission: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, use_value_admission: false}}
  IDDQN-no-value-eviction: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, use_value_eviction: false}}
  IDDQN-no-balanced-sampling: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, use_balanced_sampling: false}}
  IDDQN-no-refresh: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, use_refresh: false}}
  IDDQN-no-adaptive-target: {algo: IDDQN, adaptive_target_update: false, replay_buffer_kwargs: *paper}
  # repairs of the paper's mechanisms (docs/replay_buffer.md, "Repairs")
  IDDQN-admit-when-full: {algo: IDDQN, replay_buffer_kwargs: {<<: *paper, admit_all_until_full: true}}
  IDDQN-unbiased:
    algo: IDDQN
    replay_buffer_kwargs: {<<: *paper, admission_mode: thinning, importance_sampling: true}
  # staleness under memory pressure (MountainCar's full ER): admit-when-full with one ER-side mechanism
  # changed; the FIFO-eviction one is the class default (row IDDQN)
  IDDQN-admit-when-full-fifo0.75:
    algo: IDDQN
    replay_buffer_kwargs: {<<: *paper, admit_all_until_full: true, eviction_fifo_fraction: 0.75}
  IDDQN-admit-when-full-uniform-sampling:
    algo: IDDQN
    replay_buffer_kwargs: {<<: *paper, admit_all_until_full: true, use_balanced_sampling: false}
  IDDQN-admit-when-full-age1:  # eq. (5) with the age repair: e times likelier to go per FIFO lifetime of age
    algo: IDDQN
    replay_buffer_kwargs: {<<: *paper, admit_all_until_full: true, eviction_age_weight: 1.0}
  IDDQN-admit-when-full-age3:
    algo: IDDQN
    replay_buffer_kwargs: {<<: *paper, admit_all_until_full: true, eviction_age_weight: 3.0}
