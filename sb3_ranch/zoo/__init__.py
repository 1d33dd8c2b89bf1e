"""The RL Zoo bridge (``sb3-ranch zoo train|enjoy|optimize ...``, ``python -m sb3_ranch.zoo ...``): rl_zoo3
2.9 on the ranch tasks. Needs the ``zoo`` extra (rl_zoo3, optuna).

=============  ===================================================================================
module         content
=============  ===================================================================================
``cli``        the command: rl_zoo3's ``train()`` / ``enjoy()`` with the bridge patched in for the call
``bridge``     ``RanchExperimentManager``, ``SafeStoreDict``, ``register_algorithms``, the vec env
``enjoy``      ``enjoy`` for the ranch ids (rl_zoo3's loop cannot step a parameter-sharing env)
``samplers``   optuna search spaces around the paper's values
``errors``     one-line errors (``ZooUsageError``)
=============  ===================================================================================
"""
