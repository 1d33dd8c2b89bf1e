"""``python -m sb3_ranch.zoo train|enjoy|optimize ...``: the RL Zoo bridge of
:mod:`sb3_ranch.experiments.zoo` (also ``sb3-ranch zoo ...``)."""
