"""Replay buffers: the vectorised :class:`SumTree`, the paper's :class:`TSValueReplayBuffer` (eqs. (3)-(6))
and proportional :class:`PrioritizedReplayBuffer` (Schaul et al., 2016). See docs/replay_buffer.md."""

from sb3_ranch.buffers.base import PrioritizedReplayBufferSamples, PriorityReplayBase
from sb3_ranch.buffers.config import TSValueConfig
from sb3_ranch.buffers.contract import BufferStatistics, PriorityFeedback, TDErrorConsumer
from sb3_ranch.buffers.prioritized import PrioritizedReplayBuffer
from sb3_ranch.buffers.sum_tree import SumTree
from sb3_ranch.buffers.ts_value import TSValueReplayBuffer

__all__ = [
    "BufferStatistics",
    "PriorityFeedback",
    "TDErrorConsumer",
    "PrioritizedReplayBuffer",
    "PrioritizedReplayBufferSamples",
    "PriorityReplayBase",
    "SumTree",
    "TSValueConfig",
    "TSValueReplayBuffer",
]
