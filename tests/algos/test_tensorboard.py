"""The training and replay-buffer statistics reach TensorBoard (read back from the event files)."""

from __future__ import annotations

from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.algos.target_update import AdaptiveTargetUpdate, AdaptiveTargetUpdateConfig
from sb3_ranch.buffers import PrioritizedReplayBuffer

TRAIN_TAGS = {
    "train/loss",
    "train/td_error_abs_mean",
    "train/target_tau",
    "train/target_update_interval",
    "train/target_update_period",
}
TS_BUFFER_TAGS = {
    "buffer/size",
    "buffer/ts_flushes",
    "buffer/admitted",
    "buffer/evicted",
    "buffer/refreshed",
    "buffer/priority_mean",
    "buffer/priority_max",
    "buffer/sample_age_mean",
}


def scalar_tags(run_dir: Path) -> dict[str, list[float]]:
    accumulator = EventAccumulator(str(run_dir))
    accumulator.Reload()
    return {tag: [event.value for event in accumulator.Scalars(tag)] for tag in accumulator.Tags()["scalars"]}


def tensorboard_run(
    model_class, tmp_path: Path, steps: int, log_interval: int, **kwargs
) -> dict[str, list[float]]:
    """Train a small seeded CartPole model logging to ``tmp_path``; return its scalars by tag."""
    model = model_class(
        "MlpPolicy",
        "CartPole-v1",
        buffer_size=2000,
        learning_starts=100,
        batch_size=32,
        seed=0,
        tensorboard_log=str(tmp_path),
        **kwargs,
    )
    model.learn(steps, log_interval=log_interval)
    return scalar_tags(tmp_path / f"{model_class.__name__}_1")  # the run is named after the class


@pytest.mark.parametrize(
    ("model_class", "kwargs", "run_name", "buffer_tags"),
    [
        (IDDQN, {}, "IDDQN_1", TS_BUFFER_TAGS),
        (
            DDQN,
            {"replay_buffer_class": PrioritizedReplayBuffer},
            "DDQN_1",
            {"buffer/size", "buffer/priority_max"},
        ),
    ],
)
def test_tags_in_the_event_file(
    model_class, kwargs: dict, run_name: str, buffer_tags: set[str], tmp_path
) -> None:
    tags = tensorboard_run(model_class, tmp_path, 1500, log_interval=2, **kwargs)
    assert (tmp_path / run_name).is_dir()
    missing = (TRAIN_TAGS | buffer_tags) - set(tags)
    assert not missing, f"missing tags {sorted(missing)}; found {sorted(tags)}"
    assert all(0.0 < tau <= 1.0 for tau in tags["train/target_tau"])
    assert tags["buffer/size"][-1] > max(tags["buffer/size"][0], 0)
    if model_class is IDDQN:
        assert "train/target_hardness" in tags
        assert tags["buffer/ts_flushes"][-1] >= 1 and tags["buffer/refreshed"][-1] > 0
        assert len(set(tags["train/target_tau"])) > 1  # the adaptive rule moved tau


def test_logged_tau_is_the_rule_at_the_logged_hardness(tmp_path) -> None:
    """Over a run the adaptive rule moves tau, and each logged tau is ``tau(h)`` of the logged hardness."""
    tags = tensorboard_run(IDDQN, tmp_path, 3000, log_interval=1)
    taus, hardness = tags["train/target_tau"], tags["train/target_hardness"]
    assert len(taus) == len(hardness) > 10 and len(set(taus)) > 10  # it moves, all run long
    for tau, h in zip(taus, hardness, strict=True):
        rule = AdaptiveTargetUpdate(0.01, h, AdaptiveTargetUpdateConfig(complexity_weight=1.0))  # hardness h
        assert tau == pytest.approx(rule.tau, rel=1e-5)  # TensorBoard stores float32
        assert 0.005 <= tau <= 0.02
