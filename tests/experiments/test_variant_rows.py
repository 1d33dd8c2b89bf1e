"""The TS-buffer variants as comparison rows: each row's model trains with the variant switched on in
its replay buffer, and differs from IDDQN only there."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_ranch.experiments.spec import RunSpec, resolve_run
from sb3_ranch.experiments.training import build_model

VARIANTS = {
    "IDDQN-thinning": {"admission_mode": "thinning"},
    "IDDQN-unbiased": {"admission_mode": "thinning", "importance_sampling": True},
    "IDDQN-diversified": {"count_diversified_sampling": True},
    "IDDQN-admit-when-full-fifo-eviction": {"admit_all_until_full": True, "use_value_eviction": False},
}
SMALL = {"learning_starts": 60, "buffer_size": 100, "n_envs": 1}  # the ER fills: admission under pressure


def _run(row):
    spec = RunSpec(row, "herding", 0, n_timesteps=300, eval_episodes=1, env_kwargs={"max_cycles": 40},
                   hyperparameters=SMALL)  # fmt: skip
    return resolve_run(spec)


@pytest.mark.parametrize("row", list(VARIANTS))
def test_variant_row_trains_with_its_buffer_variant(row):
    run = _run(row)
    paper, kwargs = _run("IDDQN").entry.model_kwargs, run.entry.model_kwargs
    assert kwargs["replay_buffer_kwargs"] == {**paper["replay_buffer_kwargs"], **VARIANTS[row]}
    assert {k: v for k, v in kwargs.items() if k != "replay_buffer_kwargs"} == {
        k: v for k, v in paper.items() if k != "replay_buffer_kwargs"
    }
    model = build_model(run)
    model.learn(300)
    config = model.replay_buffer.config
    for key, value in VARIANTS[row].items():
        assert getattr(config, key) == value
    stats = model.replay_buffer.stats()
    assert stats["buffer/ts_flushes"] >= 1 and stats["buffer/admitted"] > 0
    if config.thinning:  # admitted transitions carry their 1 / pi admission weight (>= 1, not all equal 1)
        weights = model.replay_buffer._inverse_admission[: int(stats["buffer/size"])]
        assert np.all(weights >= 1.0) and weights.max() > 1.0


def test_ablations_preset_fills_the_buffer_so_eviction_acts():
    """Eq. (5) only acts on a full ER: at the preset's budget every ablation row's buffer must fill."""
    from sb3_ranch.experiments.presets import load_preset

    preset = load_preset("ablations")
    for row in preset.algorithms:
        spec = RunSpec(row, "interception", 0, n_timesteps=preset.n_timesteps, eval_episodes=1,
                       hyperparameters=preset.hyperparameters.get("*", {}))  # fmt: skip
        kwargs = resolve_run(spec).entry.model_kwargs
        buffer_kwargs = kwargs["replay_buffer_kwargs"]
        admitted_share = buffer_kwargs["admission_ratio"]
        if not buffer_kwargs.get("use_value_admission", True) or buffer_kwargs["admit_all_until_full"]:
            admitted_share = 1.0  # everything staged is admitted until the ER is full
        assert kwargs["buffer_size"] / admitted_share < 0.6 * preset.n_timesteps, row
