"""Shared machinery of the priority replay buffers: explicit-index sampling, pending new slots, IS weights,
statistics, the TD-error hook and pickling.

Both :class:`~sb3_ranch.buffers.PrioritizedReplayBuffer` and
:class:`~sb3_ranch.buffers.TSValueReplayBuffer` derive from :class:`PriorityReplayBase`, itself an SB3
:class:`~stable_baselines3.common.buffers.ReplayBuffer`: the ``(rows, n_envs, ...)`` numpy storage of SB3
is kept unchanged, and a transition's *flat index* is ``row * n_envs + env`` (C order of that layout).
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_ranch._validation import check_bool, check_range
from sb3_ranch.buffers.sum_tree import SumTree, assign_with_delta

TDErrorFn = Callable[[ReplayBufferSamples], np.ndarray]


class PrioritizedReplayBufferSamples(NamedTuple):
    """SB3's six :class:`ReplayBufferSamples` fields, then the flat ``indices`` and IS ``weights``."""

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    discounts: th.Tensor | None
    indices: np.ndarray
    weights: th.Tensor


class PriorityReplayBase(ReplayBuffer):
    """SB3 ``ReplayBuffer`` with per-transition priorities kept in a :class:`SumTree` (see subclasses).

    Direct mode (used by PER, and by the TS buffer with ``use_ts_staging=False``): :meth:`add` is SB3's row
    write plus a counter; the new slots get the maximum priority seen so far, applied in one batched tree
    update at the next :meth:`sample` (never per added transition).

    :param buffer_size: maximum number of transitions (split over ``n_envs`` like SB3).
    :param observation_space: observation space.
    :param action_space: action space.
    :param device: torch device of the sampled tensors.
    :param n_envs: number of parallel environments.
    :param optimize_memory_usage: not supported (priority writes need obs and next obs stored per slot):
        ``True`` raises ``ValueError``.
    :param handle_timeout_termination: treat ``TimeLimit.truncated`` as non-terminal, as SB3 does.
    :param prioritized_sampling: keep a sampling tree (else sample uniformly).
    :param importance_sampling: return IS weights ``(N P(i))^-beta / max_batch`` (else all ones).
    :param beta0: initial IS exponent, annealed linearly to 1 by :meth:`set_training_progress`.
    :param seed: seed of the buffer's own ``np.random.Generator``; ``None`` draws it from NumPy's global
        RNG (seeded by SB3's ``set_random_seed``).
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
        prioritized_sampling: bool = True,
        importance_sampling: bool = False,
        beta0: float = 0.4,
        seed: int | None = None,
    ) -> None:
        check_range("buffer_size", buffer_size, 1, np.inf, integer=True)
        check_range("n_envs", n_envs, 1, np.inf, integer=True)
        if optimize_memory_usage:
            raise ValueError(
                f"{type(self).__name__} does not support optimize_memory_usage=True (it writes transitions "
                "to arbitrary slots, so next observations cannot share the observation array); use False, or "
                "SB3's ReplayBuffer (replay_buffer_class) for memory-efficient uniform replay"
            )
        if isinstance(observation_space, spaces.Dict):
            raise ValueError(
                f"observation_space: {type(self).__name__} stores array observations; Dict spaces are not "
                "supported (IDDQN falls back to SB3's DictReplayBuffer for them)"
            )
        check_bool("importance_sampling", importance_sampling)
        check_range("beta0", beta0, 0.0, 1.0)
        if seed is not None:
            check_range("seed", seed, 0, 2**63 - 1, integer=True)
        super().__init__(
            buffer_size, observation_space, action_space, device, n_envs, False, handle_timeout_termination
        )
        self.capacity = self.buffer_size * self.n_envs
        self.importance_sampling = bool(importance_sampling)
        self.beta0 = float(beta0)
        # NumPy's global RNG is what SB3's set_random_seed seeds: runs stay reproducible
        self.seed = int(np.random.randint(2**31)) if seed is None else int(seed)  # noqa: NPY002
        self.rng = np.random.default_rng(self.seed)
        self._sample_tree = SumTree(self.capacity) if prioritized_sampling else None
        self._td_error_fn: TDErrorFn | None = None
        self._normalize_env: VecNormalize | None = None
        self._reset_bookkeeping()

    # ------------------------------------------------------------------ state
    def _reset_bookkeeping(self) -> None:
        self._priority = np.zeros(self.capacity, dtype=np.float64)  # current priority of each slot
        self._birth = np.zeros(self.capacity, dtype=np.int64)  # add() call that collected the slot
        self._count = 0  # valid slots are [0, _count) (filled in order)
        self._n_adds = 0
        self._pending_rows = 0  # direct mode: rows written since the last tree update
        self._max_priority = 1.0
        self._priority_sum = 0.0
        self._progress = 0.0
        self._last_sample_age = 0.0
        self._last_sampled: np.ndarray | None = None  # the indices the last sample returned
        self.n_admitted = 0
        self.n_evicted = 0
        if self._sample_tree is not None:
            self._sample_tree.rebuild(np.empty(0))

    def reset(self) -> None:
        """Empty the buffer (storage, priorities, counters)."""
        super().reset()
        self._reset_bookkeeping()

    def size(self) -> int:
        """Number of stored rows, as SB3 counts them (stored transitions / ``n_envs``, rounded up); rows
        written since the last tree update count (the buffer is not changed)."""
        return -(-self._stored_count() // self.n_envs)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_td_error_fn"] = None  # the algorithm re-attaches it after load_replay_buffer
        state["_normalize_env"] = None
        return state

    # ------------------------------------------------------------------ hooks
    def attach_td_error_fn(self, fn: TDErrorFn | None) -> None:
        """Attach ``fn(samples: ReplayBufferSamples) -> np.ndarray`` returning TD errors (eq. (3)), shape
        ``(batch,)``. Not pickled: re-attach after loading."""
        if fn is not None and not callable(fn):
            raise ValueError(f"fn must be callable or None, got {fn!r}")
        self._td_error_fn = fn

    def set_training_progress(self, fraction_done: float) -> None:
        """Anneal the IS exponent: ``beta = beta0 + (1 - beta0) * fraction_done``."""
        check_range("fraction_done", fraction_done, 0.0, 1.0)
        self._progress = float(fraction_done)

    @property
    def beta(self) -> float:
        """Current importance-sampling exponent."""
        return self.beta0 + (1.0 - self.beta0) * self._progress

    # ------------------------------------------------------------------ subclass interface
    @abstractmethod  # SB3's BaseBuffer is an ABC, so a subclass without it cannot be built
    def _priority_from_td(self, td_errors: np.ndarray) -> np.ndarray:
        """Priority of a transition with TD error ``td_errors``."""

    def _sampling_weight(self, priority: np.ndarray, slots: np.ndarray) -> np.ndarray:
        """Sampling-tree leaf values of ``slots`` with ``priority`` (PER: the priority itself)."""
        return priority

    def _write_slots(self, slots: np.ndarray, priority: np.ndarray) -> None:
        """Record new ``priority`` values for the valid int64 ``slots`` (a repeated slot: the last value
        wins); subclasses extend it."""
        self._priority_sum += assign_with_delta(self._priority, slots, priority)
        if self._sample_tree is not None:
            self._sample_tree.assign(slots, self._sampling_weight(priority, slots))

    def _admit_slots(self, slots: np.ndarray, priority: np.ndarray) -> None:
        """Record newly stored transitions in ``slots`` with their first ``priority``."""
        self._write_slots(slots, priority)

    def _on_sampled(self, indices: np.ndarray) -> None:
        """Called by :meth:`update_priorities` with the (possibly repeated) trained indices."""

    # ------------------------------------------------------------------ add (direct mode)
    def _add_direct(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        flat = self.pos * self.n_envs
        self._birth[flat : flat + self.n_envs] = self._n_adds
        self.n_admitted += self.n_envs
        self.n_evicted += self.n_envs if self.full else 0
        ReplayBuffer.add(self, obs, next_obs, action, reward, done, infos)
        self._pending_rows = min(self._pending_rows + 1, self.buffer_size)

    def _pending_slots(self) -> np.ndarray:
        """Flat slots of the rows written since the last tree update (direct mode), oldest first."""
        rows = (self.pos - self._pending_rows + np.arange(self._pending_rows)) % self.buffer_size
        return (rows[:, None] * self.n_envs + np.arange(self.n_envs)).reshape(-1)

    def _stored_count(self) -> int:
        """Stored transitions, including the rows written since the last tree update (SB3's ``pos`` and
        ``full``: direct mode writes rows in SB3's order)."""
        if self._pending_rows == 0:
            return self._count
        return self.capacity if self.full else self.pos * self.n_envs

    def _apply_pending(self) -> None:
        """Give the rows written since the last call the maximum priority, in one batched update.

        Called only where the buffer changes anyway (``sample``, ``update_priorities``, a TS flush), never
        by ``size`` or ``stats``: logging must not split the batch (the running priority sum would be
        rounded differently, and a seeded run would depend on its log interval).
        """
        if self._pending_rows == 0:
            return
        slots = self._pending_slots()
        self._count = self._stored_count()
        self._pending_rows = 0
        self._admit_slots(slots, np.full(slots.size, self._max_priority))

    # ------------------------------------------------------------------ sampling
    def _samples_at(
        self,
        source: ReplayBuffer,
        flat: np.ndarray,
        env: VecNormalize | None = None,
        device: th.device | None = None,
    ) -> ReplayBufferSamples:
        """SB3's ``ReplayBuffer._get_samples`` at given flat indices (SB3 2.9 draws env indices at random).

        The same five arrays and the same timeout rule (``done * (1 - timeout)``); gathered through flat
        ``(rows * n_envs, ...)`` views, and, as every gathered array is a fresh copy, handed to torch
        without a second copy.
        """

        def take(array: np.ndarray) -> np.ndarray:
            return np.take(array.reshape(-1, *array.shape[2:]), flat, axis=0)

        data = (
            self._normalize_obs(take(source.observations), env),
            take(source.actions),
            self._normalize_obs(take(source.next_observations), env),
            (take(source.dones) * (1 - take(source.timeouts))).reshape(-1, 1),
            self._normalize_reward(take(source.rewards).reshape(-1, 1), env),
        )
        return ReplayBufferSamples(*(self._as_tensor(array, device) for array in data))

    def _as_tensor(self, array: np.ndarray, device: th.device | None = None) -> th.Tensor:
        """A tensor on ``device`` (default ``self.device``) sharing ``array``'s memory on CPU (callers pass
        fresh arrays)."""
        device = self.device if device is None else device
        if device.type == "cpu":
            return th.from_numpy(np.ascontiguousarray(array))
        return th.as_tensor(array, device=device)

    def _evaluate_td(self, source: ReplayBuffer, flat: np.ndarray) -> np.ndarray:
        """TD errors (eq. (3)) of ``source``'s flat slots, from the attached hook, in one call."""
        if self._td_error_fn is None:
            raise RuntimeError(
                f"{type(self).__name__} needs TD errors (eq. (3)) now but no function is attached: call "
                "buffer.attach_td_error_fn(fn) (IDDQN does this itself, also after load_replay_buffer)"
            )
        # on the CPU, like everything SB3's buffers do outside ``sample``: the hook moves them to its network
        samples = self._samples_at(source, flat, self._normalize_env, device=th.device("cpu"))
        td = np.asarray(self._td_error_fn(samples), dtype=np.float64).reshape(-1)
        if td.shape != flat.shape or not np.isfinite(td).all():
            raise ValueError(
                f"the TD-error function must return {flat.size} finite values, got shape {td.shape}"
            )
        return td

    def _draw_indices(self, batch_size: int) -> np.ndarray:
        if self._sample_tree is None:
            return self.rng.integers(0, self._count, size=batch_size)
        return self._sample_tree.sample(batch_size, self.rng)

    def _stored_weights(self, indices: np.ndarray) -> np.ndarray | None:
        """Per-transition loss factors stored with the sampled ``indices`` (TS thinning: ``1 / pi``,
        normalised), multiplied into the IS weights; ``None``: none."""
        return None

    def _importance_weights(self, indices: np.ndarray) -> th.Tensor:
        """IS weights ``(N P(i))^-beta`` over the batch maximum (as Dopamine; <= 1), times the stored
        weights if any (:meth:`_stored_weights`), shape ``(batch, 1)``."""
        stored = self._stored_weights(indices)
        if not self.importance_sampling or self._sample_tree is None:
            if stored is not None:
                return self._as_tensor(stored.astype(np.float32).reshape(-1, 1))
            return self._as_tensor(np.ones((indices.size, 1), dtype=np.float32))
        prob = self._sample_tree.get(indices) / self._sample_tree.total
        weights = (self._count * prob) ** (-self.beta)
        weights = weights / weights.max()
        if stored is not None:
            weights = weights * stored
        return self._as_tensor(weights.astype(np.float32).reshape(-1, 1))

    def _prepare_sampling(self) -> None:
        """Hook run at the start of :meth:`sample` (after pending slots are applied)."""

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> PrioritizedReplayBufferSamples:
        """Draw ``batch_size`` transitions (with replacement) by priority, or uniformly.

        :param batch_size: number of transitions.
        :param env: optional ``VecNormalize`` used to normalise observations and rewards (also remembered
            for the TD evaluations of later flushes).
        :return: SB3's six fields, then ``indices`` (flat int64) and ``weights`` (tensor ``(batch, 1)``).
        """
        check_range("batch_size", batch_size, 1, np.inf, integer=True)
        self._normalize_env = env
        self._apply_pending()
        self._prepare_sampling()
        if self._count == 0:
            raise ValueError(f"cannot sample from an empty {type(self).__name__}: add transitions first")
        indices = self._last_sampled = self._draw_indices(batch_size)
        indices.flags.writeable = False  # update_priorities trusts this very array without a range check
        samples = self._samples_at(self, indices, env)
        self._last_sample_age = float(self._n_adds - self._birth[indices].mean())
        return PrioritizedReplayBufferSamples(
            *samples, indices=indices, weights=self._importance_weights(indices)
        )

    def update_priorities(self, indices: np.ndarray, td_errors: np.ndarray) -> None:
        """Give the sampled ``indices`` the priority of their new TD errors (one batched tree update).

        Repeated indices: the last TD error wins for the priority; the TS buffer counts every occurrence.

        :param indices: flat indices returned by :meth:`sample`.
        :param td_errors: new TD errors (sign ignored), same length.
        """
        # the (read-only) array the last sample returned holds valid slots; _count shrinks only by reset
        known_valid = indices is self._last_sampled
        indices = np.asarray(indices, dtype=np.int64).reshape(-1)
        td_errors = np.asarray(td_errors, dtype=np.float64).reshape(-1)
        if indices.shape != td_errors.shape:
            raise ValueError(
                f"indices and td_errors must have the same length, got {indices.size} and {td_errors.size}"
            )
        if indices.size == 0:
            return
        self._apply_pending()
        if not known_valid and (indices.min() < 0 or indices.max() >= self._count):
            raise ValueError(f"indices must lie in [0, {self._count}) (stored transitions)")
        if not np.isfinite(td_errors).all():
            raise ValueError("td_errors must be finite")
        priority = self._priority_from_td(td_errors)
        self._max_priority = max(self._max_priority, float(priority.max()))
        self._on_sampled(indices)
        self._write_slots(indices, priority)

    # ------------------------------------------------------------------ statistics
    def stats(self) -> dict[str, float]:
        """Cheap logging statistics (``buffer/...`` keys), without changing the buffer: rows written since
        the last tree update count at the maximum priority they will get."""
        count = self._stored_count()
        priority, priority_sum = self._priority, self._priority_sum
        if self._pending_rows:  # the values _apply_pending will record, computed on a copy
            priority = priority.copy()
            slots = self._pending_slots()
            priority_sum += assign_with_delta(priority, slots, np.full(slots.size, self._max_priority))
        return {
            "buffer/size": float(count),
            "buffer/admitted": float(self.n_admitted),
            "buffer/evicted": float(self.n_evicted),
            "buffer/priority_mean": priority_sum / count if count else 0.0,
            "buffer/priority_max": float(priority[:count].max()) if count else 0.0,
            "buffer/sample_age_mean": self._last_sample_age,
        }
