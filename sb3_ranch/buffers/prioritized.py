"""Proportional prioritized experience replay (Schaul et al., 2016) on the vectorised sum tree.

``DDQN(replay_buffer_class=PrioritizedReplayBuffer)`` is PER-DDQN: the algorithm calls
:meth:`~PrioritizedReplayBuffer.update_priorities` with the new ``|delta|`` after each gradient step,
multiplies its loss by ``samples.weights`` and anneals ``beta`` through ``set_training_progress``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from sb3_ranch._validation import check_range
from sb3_ranch.buffers.base import PriorityReplayBase


class PrioritizedReplayBuffer(PriorityReplayBase):
    """Proportional PER: ``P(i) = p_i / sum_j p_j`` with ``p_i = (|delta_i| + epsilon) ** alpha``.

    New transitions enter at the maximum priority seen so far (so each is replayed at least about once);
    the tree update for them is batched at the next :meth:`sample`. Overwriting is FIFO, as in SB3.
    Importance-sampling weights ``w_i = (N P(i)) ** -beta``, normalised by the batch maximum, with
    ``beta`` annealed linearly from ``beta0`` to 1 by :meth:`set_training_progress`.

    :param buffer_size: maximum number of transitions.
    :param observation_space: observation space.
    :param action_space: action space.
    :param device: torch device of the sampled tensors.
    :param n_envs: number of parallel environments.
    :param optimize_memory_usage: must be False (``True`` raises ``ValueError``).
    :param handle_timeout_termination: treat ``TimeLimit.truncated`` as non-terminal, as SB3 does.
    :param alpha: priority exponent alpha >= 0 (0 is uniform replay); Schaul et al.: 0.6.
    :param beta0: initial IS exponent in [0, 1]; Schaul et al.: 0.4.
    :param epsilon: priority offset epsilon > 0 so that no transition has zero probability.
    :param importance_sampling: return IS weights (True, standard PER) or all ones.
    :param seed: seed of the buffer's ``np.random.Generator``; ``None`` draws it from NumPy's global RNG.
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        *,
        alpha: float = 0.6,
        beta0: float = 0.4,
        epsilon: float = 1e-6,
        importance_sampling: bool = True,
        seed: int | None = None,
    ) -> None:
        check_range("alpha", alpha, 0.0, np.inf)
        check_range("epsilon", epsilon, 0.0, np.inf, low_open=True)
        self.alpha = float(alpha)
        self.epsilon = float(epsilon)
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device,
            n_envs,
            optimize_memory_usage,
            handle_timeout_termination,
            prioritized_sampling=True,
            importance_sampling=importance_sampling,
            beta0=beta0,
            seed=seed,
        )

    def _priority_from_td(self, td_errors: np.ndarray) -> np.ndarray:
        return (np.abs(td_errors) + self.epsilon) ** self.alpha

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """SB3's row write; the new slots get the maximum priority at the next :meth:`sample`."""
        self._n_adds += 1
        self._add_direct(obs, next_obs, action, reward, done, infos)
