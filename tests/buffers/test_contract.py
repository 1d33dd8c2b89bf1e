"""The buffer contract (``sb3_ranch.buffers.contract``): ``size()`` and ``stats()`` only read.

The buffers batch the tree update of new rows (direct mode: PER, the TS buffer without staging) until the
next ``sample``; asking for the size or the logging statistics in between must neither apply that batch
early nor change anything else, so a seeded run does not depend on when it logs.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from buffer_helpers import ACTION_SPACE, OBS_SPACE, Feeder, make_ts_buffer

from sb3_ranch.buffers import PrioritizedReplayBuffer
from sb3_ranch.buffers.base import PriorityReplayBase

BUFFERS = {
    "per": lambda feeder: PrioritizedReplayBuffer(
        12, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=feeder.n_envs, seed=0
    ),
    "ts_direct": lambda feeder: make_ts_buffer(feeder, 12, use_ts_staging=False, ts_size=6),
    "ts_staged": lambda feeder: make_ts_buffer(feeder, 12, ts_size=6),
}


def _fill(buffer, feeder: Feeder, ask: bool) -> list[tuple[int, dict[str, float]]]:
    """Adds that wrap the ER, samples and priority updates in between; ``ask``: size/stats after every add."""
    rng = np.random.default_rng(1)
    answers = []
    for step in range(40):
        feeder.add(buffer, sigma=rng.uniform(0.0, 3.0))
        if ask:
            answers.append((buffer.size(), buffer.stats()))
        if step % 7 == 6:
            samples = buffer.sample(5)
            buffer.update_priorities(samples.indices, rng.uniform(0.0, 3.0, 5))
    return answers


@pytest.mark.parametrize("kind", BUFFERS)
@pytest.mark.parametrize("n_envs", [1, 3])
def test_size_and_stats_do_not_change_the_buffer(kind, n_envs):
    feeders = Feeder(n_envs=n_envs), Feeder(n_envs=n_envs)
    asked, quiet = (BUFFERS[kind](feeder) for feeder in feeders)
    answers = _fill(asked, feeders[0], ask=True)
    _fill(quiet, feeders[1], ask=False)
    assert pickle.dumps(asked) == pickle.dumps(quiet)  # every array, counter, tree and the generator
    assert asked._pending_rows == quiet._pending_rows
    sizes = [size for size, _ in answers]
    assert sizes == sorted(sizes) and sizes[-1] == 12 // n_envs


@pytest.mark.parametrize("kind", ["per", "ts_direct"])
def test_stats_count_pending_rows_as_the_next_sample_records_them(kind, feeder3):
    buffer = BUFFERS[kind](feeder3)
    _fill(buffer, feeder3, ask=False)
    feeder3.add(buffer, sigma=1.0)
    assert buffer._pending_rows > 0
    before = buffer.stats(), buffer.size()
    buffer.sample(1)  # applies the pending rows
    assert buffer._pending_rows == 0
    after = buffer.stats(), buffer.size()
    assert before[1] == after[1]
    assert {k: v for k, v in before[0].items() if k != "buffer/sample_age_mean"} == {
        k: v for k, v in after[0].items() if k != "buffer/sample_age_mean"
    }


def test_priority_base_needs_its_priority_hook() -> None:
    """``_priority_from_td`` is abstract: a buffer subclass that forgets it fails at construction."""
    with pytest.raises(TypeError, match="_priority_from_td"):
        PriorityReplayBase(10, OBS_SPACE, ACTION_SPACE)
