"""Experiment tooling: the paper's comparison as one command (``sb3-ranch``, docs/experiments.md).

======================  =====================================================================
module                  content
======================  =====================================================================
``algorithms``          the rows of the comparison (IDDQN, MADDQN, MATD3, MADQN, PER-DDQN, Heuristic,
                        IDDQN ablations)
``presets``             ``zoo_hparams/presets/*.yml``: grid and budgets
``training``            one run: model from ``zoo_hparams/<algo>.yml``, train, evaluate, result record
``evaluation``          greedy episodes on a ``ParallelEnv`` and the paper's metrics
``callbacks``           TensorBoard task metrics, learning curves, checkpoints, save on Ctrl-C
``runner``              the grid: resume, ``--jobs`` processes, Ray
``stats``               rank-sum, IQM, stratified bootstrap CIs, Holm, probability of improvement
``report``, ``plots``   ``report.md``, CSV/JSON, PNG figures; ``paper`` holds the paper's numbers
``cli``, ``commands``   the ``sb3-ranch`` console script
``hparams``, ``zoo``    safe hyperparameter loader and the RL Zoo bridge
======================  =====================================================================
"""
