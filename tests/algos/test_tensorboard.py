"""The training and replay-buffer statistics reach TensorBoard (read back from the event files)."""

from __future__ import annotations

from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_ranch import DDQN, IDDQN
from sb3_ranch.buffers import PrioritizedReplayBuffer

TRAIN_TAGS = {"train/loss", "train/td_error_abs_mean", "train/target_tau", "train/target_update_interval"}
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
    model.learn(1500, log_interval=2)
    tags = scalar_tags(tmp_path / run_name)  # the run is named after the class
    missing = (TRAIN_TAGS | buffer_tags) - set(tags)
    assert not missing, f"missing tags {sorted(missing)}; found {sorted(tags)}"
    assert all(0.0 < tau <= 1.0 for tau in tags["train/target_tau"])
    assert tags["buffer/size"][-1] > max(tags["buffer/size"][0], 0)
    if model_class is IDDQN:
        assert tags["buffer/ts_flushes"][-1] >= 1 and tags["buffer/refreshed"][-1] > 0
        assert len(set(tags["train/target_tau"])) > 1  # the adaptive rule moved tau
