"""The paper's temporary-storage (TS) value replay buffer, eqs. (3)-(6) (docs/replay_buffer.md).

Data path: ``add`` writes one row into the TS (a plain array write). When the TS holds K transitions it is
*flushed*, all in batch:

1. the TD errors sigma of the K staged transitions are computed by the attached hook (eq. (3), one call)
   and turned into priorities ``y = (|sigma| + beta) ** chi``;
2. admission: ``round(0.7 K)`` of them are drawn without replacement by eq. (4), the rest are discarded;
3. refresh: ``refresh_size`` ER transitions drawn by eq. (4) (which weighs the selection counts ``m_i``)
   get their TD errors re-evaluated (eq. (3), a second hook call), and so a new current and initial priority;
4. eviction: admitted transitions fill free ER slots, then overwrite slots drawn by eq. (5) (softmin of the
   initial priority), a ``eviction_fifo_fraction`` share of them in FIFO order so the ER cannot freeze
   (``eviction_age_weight`` > 0 adds an age term to eq. (5): older transitions make way first);
5. the TS is cleared.

Training batches are drawn in proportion to eq. (6); after each gradient step the algorithm calls
``update_priorities`` with the new ``|sigma|`` (priority update, ``m_i += 1``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from sb3_ranch.buffers.base import PriorityReplayBase
from sb3_ranch.buffers.config import TSValueConfig
from sb3_ranch.buffers.equations import (
    balanced_priority,
    eviction_log_weights,
    td_priority,
    thinning_probabilities,
    value_weights,
)
from sb3_ranch.buffers.sum_tree import SumTree, add_one_at, assign_with_delta

#: exp(-600) ~ 1e-261 is still a normal float64: the age repair rebases its leaves before they underflow
_LOG_UNDERFLOW = 600.0
_STORED_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


class TSValueReplayBuffer(PriorityReplayBase):
    """Temporary-storage value replay buffer of the improved DDQN (eqs. (3)-(6)).

    Needs TD errors: attach ``fn(samples: ReplayBufferSamples) -> np.ndarray`` with
    :meth:`attach_td_error_fn` (IDDQN does); a flush without it raises ``RuntimeError``, unless every
    TD-reading mechanism is off. With every switch off it is a uniform FIFO replay buffer like SB3's.

    Without TS staging (``use_ts_staging=False``) transitions go straight into the ER (SB3's row write) at
    the maximum priority; nothing is staged, so value admission and value eviction do not act (FIFO),
    while the refresh still runs every K added transitions.

    :param buffer_size: ER capacity in transitions (split over ``n_envs`` like SB3).
    :param observation_space: observation space.
    :param action_space: action space.
    :param device: torch device of the sampled tensors.
    :param n_envs: number of parallel environments; the TS holds ``max(1, K // n_envs)`` rows.
    :param optimize_memory_usage: must be False (``True`` raises ``ValueError``).
    :param handle_timeout_termination: treat ``TimeLimit.truncated`` as non-terminal, as SB3 does.
    :param seed: seed of the buffer's ``np.random.Generator``; ``None`` draws it from NumPy's global RNG.
    :param config_kwargs: the fields of :class:`~sb3_ranch.buffers.config.TSValueConfig` (keyword only):
        ``ts_size`` (K), ``admission_ratio`` (0.7), ``admit_all_until_full``, ``admission_exponent`` (chi),
        ``admission_offset`` (beta of eq. (4)), ``count_offset`` (phi), ``eviction_scale`` (eta),
        ``eviction_exponent`` (w), ``eviction_offset`` (mu), ``eviction_fifo_fraction``,
        ``eviction_age_weight`` (lambda), ``balance_weight`` (z), ``balance_epsilon`` (epsilon),
        ``refresh_size``, ``importance_sampling``, ``beta0`` and the switches ``use_ts_staging``,
        ``use_value_admission``, ``use_value_eviction``, ``use_balanced_sampling``, ``use_refresh``.
    """

    #: relative drift of the mean priority n (eq. (6)) that triggers an O(N) rebuild of the sampling tree
    MEAN_DRIFT_TOLERANCE = 0.05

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
        seed: int | None = None,
        **config_kwargs: Any,
    ) -> None:
        unknown = set(config_kwargs) - set(TSValueConfig.__dataclass_fields__)
        if unknown:
            raise ValueError(
                f"unknown TSValueReplayBuffer arguments {sorted(unknown)}; allowed: "
                f"{sorted(TSValueConfig.__dataclass_fields__)}"
            )
        self.config = cfg = TSValueConfig(**config_kwargs)
        self._mean_ref = 0.0
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device,
            n_envs,
            optimize_memory_usage,
            handle_timeout_termination,
            prioritized_sampling=cfg.use_balanced_sampling,
            importance_sampling=cfg.importance_sampling,
            beta0=cfg.beta0,
            seed=seed,
        )
        self.ts_rows = max(1, cfg.resolved_ts_size(self.capacity) // self.n_envs)
        self.ts_size = self.ts_rows * self.n_envs  # K, a multiple of n_envs
        self.refresh_size = self.ts_size if cfg.refresh_size is None else int(cfg.refresh_size)
        self._ts = (
            ReplayBuffer(
                self.ts_size,
                observation_space,
                action_space,
                "cpu",
                self.n_envs,
                handle_timeout_termination=handle_timeout_termination,
            )
            if cfg.use_ts_staging
            else None
        )
        self._ts_birth = np.zeros(self.ts_rows, dtype=np.int64)
        self._refresh_tree = SumTree(self.capacity) if cfg.use_refresh else None
        self._eviction_tree = (
            SumTree(self.capacity) if cfg.use_value_eviction and cfg.use_ts_staging else None
        )
        self._reset_ts_bookkeeping()

    # ------------------------------------------------------------------ state
    def _reset_ts_bookkeeping(self) -> None:
        self._initial_priority = np.zeros(self.capacity, dtype=np.float64)  # y_i of eq. (5)
        self._eviction_log_odds = np.zeros(self.capacity, dtype=np.float64)  # age repair of eq. (5)
        self._eviction_shift = 0.0
        self._counts = np.zeros(self.capacity, dtype=np.int64)  # m_i of eq. (4)
        # thinning variant: 1 / pi_i of each stored slot (0 while free), and its sum over the ER
        self._inverse_admission = np.zeros(self.capacity) if self.config.thinning else None
        self._inverse_admission_sum = 0.0
        self._fifo_cursor = 0
        self._adds_since_flush = 0
        self._mean_ref = 0.0
        self.n_flushes = 0
        self.n_rebuilds = 0  # O(N) rebuilds of the sampling tree after a drift of the mean priority n
        self.n_refreshed = 0
        self.n_discarded = 0
        for tree in (self._refresh_tree, self._eviction_tree):
            if tree is not None:
                tree.rebuild(np.empty(0))
        if self._ts is not None:
            self._ts.reset()

    def reset(self) -> None:
        """Empty the ER, the TS, the priorities and the counters."""
        super().reset()
        self._reset_ts_bookkeeping()

    @property
    def n_staged(self) -> int:
        """Transitions waiting in the TS."""
        if self._ts is None:
            return 0
        return (self._ts.buffer_size if self._ts.full else self._ts.pos) * self.n_envs

    # ------------------------------------------------------------------ priorities -> tree leaves
    def _priority_from_td(self, td_errors: np.ndarray) -> np.ndarray:
        return td_priority(td_errors, self.config.admission_offset, self.config.admission_exponent)

    def _sampling_weight(self, priority: np.ndarray, slots: np.ndarray) -> np.ndarray:
        cfg = self.config
        weight = balanced_priority(
            priority, self._mean_ref, cfg.balance_weight, cfg.balance_epsilon
        )  # eq. (6)
        if cfg.count_diversified_sampling:  # variant: m_i of eq. (4) spreads the draws, 1 / log(phi + m_i)
            weight = weight / np.log(cfg.count_offset + self._counts[slots])
        return weight

    def _write_slots(self, slots: np.ndarray, priority: np.ndarray) -> None:
        super()._write_slots(slots, priority)
        if self._refresh_tree is not None:  # eq. (4) over the ER
            self._refresh_tree.assign(
                slots, value_weights(priority, self._counts[slots], self.config.count_offset)
            )

    def _set_initial_priority(self, slots: np.ndarray, priority: np.ndarray) -> None:
        self._initial_priority[slots] = priority
        if self._eviction_tree is None:
            return
        cfg = self.config
        log_w = eviction_log_weights(
            priority, cfg.eviction_scale, cfg.eviction_exponent, cfg.eviction_offset
        )  # eq. (5) numerators
        if cfg.eviction_age_weight > 0.0:
            self._assign_age_aware_eviction(slots, log_w)
        else:
            self._eviction_tree.assign(slots, np.exp(log_w))

    def _assign_age_aware_eviction(self, slots: np.ndarray, log_w: np.ndarray) -> None:
        """Eq. (5) with the age repair: ``log_w - lambda * birth / L`` (a common ``+ lambda * now / L``
        cancels in the normalisation, so stored leaves need no update as time passes).

        Leaves hold ``exp(log_odds - shift)``; when the newest ones would underflow, the shift moves to the
        largest stored log-odds and the tree is rebuilt once (about every ``600 / lambda`` FIFO lifetimes).
        """
        lifetime = self.capacity / self.n_envs
        log_odds = log_w - self.config.eviction_age_weight * self._birth[slots] / lifetime
        self._eviction_log_odds[slots] = log_odds
        if log_odds.min() - self._eviction_shift < -_LOG_UNDERFLOW:
            stored = self._eviction_log_odds[: self._count]  # slots [0, count) are filled, these included
            self._eviction_shift = float(stored.max())
            self._eviction_tree.rebuild(np.exp(stored - self._eviction_shift))
            return
        self._eviction_tree.assign(slots, np.exp(log_odds - self._eviction_shift))

    def _admit_slots(
        self, slots: np.ndarray, priority: np.ndarray, inverse_probability: np.ndarray | None = None
    ) -> None:
        self._counts[slots] = 0
        if self._inverse_admission is not None:
            weight = np.ones(slots.size) if inverse_probability is None else inverse_probability
            self._inverse_admission_sum += assign_with_delta(self._inverse_admission, slots, weight)
        self._set_initial_priority(slots, priority)
        self._write_slots(slots, priority)

    def _on_sampled(self, indices: np.ndarray) -> None:
        add_one_at(self._counts, indices)  # m_i, duplicates counted

    # ------------------------------------------------------------------ add and flush
    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Stage one row of ``n_envs`` transitions in the TS (or write it to the ER without staging);
        flush every K transitions."""
        self._n_adds += 1
        if self._ts is None:
            self._add_direct(obs, next_obs, action, reward, done, infos)
            self._adds_since_flush += 1
            if self.config.use_refresh and self._adds_since_flush >= self.ts_rows:
                self._flush()
            return
        self._ts_birth[self._ts.pos] = self._n_adds
        self._ts.add(obs, next_obs, action, reward, done, infos)
        if self._ts.full:
            self._flush()

    def flush(self) -> None:
        """Flush the TS now, even if it is not full (``sample`` does it when the ER is still empty)."""
        self._flush()

    def _flush(self) -> None:
        self._adds_since_flush = 0
        self.n_flushes += 1
        self._apply_pending()
        if self._ts is None or self.n_staged == 0:
            self._refresh()
            return
        staged = np.arange(self.n_staged)  # flat TS indices
        if self.config.needs_td_errors:
            priority = self._priority_from_td(self._evaluate_td(self._ts, staged))  # eq. (3)
            self._max_priority = max(self._max_priority, float(priority.max()))
        else:
            priority = np.full(staged.size, self._max_priority)
        keep, inverse_probability = self._select_admitted(priority)
        self._refresh()
        slots = self._allocate_slots(keep.size)
        self._copy_from_ts(staged[keep], slots)
        self._admit_slots(slots, priority[keep], inverse_probability)
        self.n_admitted += keep.size
        self.n_discarded += staged.size - keep.size
        self._ts.pos, self._ts.full = 0, False
        self._sync_sb3_cursor()

    def _select_admitted(self, priority: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Positions of the staged transitions that enter the ER, and their ``1 / pi`` (thinning only).

        Paper (``admission_mode="eq4"``): ``round(ratio * K)`` drawn without replacement by eq. (4) (Gumbel
        top-k on its log-numerator). Thinning: each one independently with ``pi_i = clip(c y_i, pi_min, 1)``,
        ``sum pi = ratio * K``. Without value admission, or with ``admit_all_until_full`` while the ER has
        room for the whole TS: all of them (weight 1).
        """
        cfg = self.config
        n = priority.size
        if cfg.admit_all_until_full and self._count + n <= self.capacity:  # room for all: nothing must go
            return np.arange(n), (np.ones(n) if cfg.thinning else None)
        if cfg.thinning:
            pi = thinning_probabilities(priority, cfg.admission_ratio * n, cfg.admission_min_probability)
            keep = np.flatnonzero(self.rng.random(n) < pi)
            if keep.size == 0 and self._count == 0:  # an empty ER cannot be sampled: keep the likeliest one
                keep = np.array([int(np.argmax(pi))])
            return keep, 1.0 / pi[keep]
        n_admit = max(1, round(cfg.admission_ratio * n))
        if not cfg.use_value_admission or n_admit >= n:
            return np.arange(n), None
        # eq. (4) with m_i = 0: the count factor log(phi) is common to all staged transitions
        with np.errstate(divide="ignore"):
            keys = np.log(priority) + self.rng.gumbel(size=n)
        return np.sort(np.argpartition(-keys, n_admit - 1)[:n_admit]), None

    def _refresh(self) -> None:
        """Re-evaluate (eq. (3)) ER transitions drawn without replacement by eq. (4)."""
        tree = self._refresh_tree
        if tree is None or self._count == 0 or tree.total <= 0.0:
            return
        slots = np.sort(tree.sample_distinct(min(self.refresh_size, self._count), self.rng))
        priority = self._priority_from_td(self._evaluate_td(self, slots))
        self._max_priority = max(self._max_priority, float(priority.max()))
        self._set_initial_priority(slots, priority)
        self._write_slots(slots, priority)
        self.n_refreshed += slots.size

    # ------------------------------------------------------------------ eviction
    def _allocate_slots(self, n: int) -> np.ndarray:
        """``n`` distinct ER slots for admitted transitions: free slots first, then evictions."""
        n_free = min(n, self.capacity - self._count)
        free = np.arange(self._count, self._count + n_free)
        self._count += n_free
        if n_free == n:
            return free
        self.n_evicted += n - n_free
        return np.concatenate([free, self._evict(n - n_free)])

    def _evict(self, n: int) -> np.ndarray:
        """Slots to overwrite: a FIFO share (age guard) plus draws without replacement by eq. (5)."""
        if self._eviction_tree is None:
            return self._take_fifo(n)
        fifo = self._take_fifo(math.ceil(self.config.eviction_fifo_fraction * n))
        self._eviction_tree.assign(fifo, np.zeros(fifo.size))  # overwritten anyway: exclude from eq. (5)
        by_value = self._eviction_tree.sample_distinct(n - fifo.size, self.rng) if n > fifo.size else fifo[:0]
        chosen = np.concatenate([fifo, by_value])
        if chosen.size < n:  # eq. (5) mass underflowed or was too concentrated: complete in FIFO order
            candidates = (self._fifo_cursor + np.arange(self.capacity)) % self.capacity
            candidates = candidates[~np.isin(candidates, chosen)][: n - chosen.size]
            self._fifo_cursor = int(candidates[-1] + 1) % self.capacity
            chosen = np.concatenate([chosen, candidates])
        return chosen

    def _take_fifo(self, n: int) -> np.ndarray:
        slots = (self._fifo_cursor + np.arange(n)) % self.capacity
        self._fifo_cursor = (self._fifo_cursor + n) % self.capacity
        return slots

    def _copy_from_ts(self, staged: np.ndarray, slots: np.ndarray) -> None:
        src_rows, src_envs = staged // self.n_envs, staged % self.n_envs
        dst_rows, dst_envs = slots // self.n_envs, slots % self.n_envs
        for name in _STORED_ARRAYS:
            getattr(self, name)[dst_rows, dst_envs] = getattr(self._ts, name)[src_rows, src_envs]
        self._birth[slots] = self._ts_birth[src_rows]

    def _sync_sb3_cursor(self) -> None:
        """Set SB3's ``pos`` / ``full`` after a flush (staging mode only; without staging SB3's own ``add``
        keeps them).

        ``full`` keeps SB3's meaning: every ER slot holds a transition. ``pos`` keeps it until then (the
        row the next admitted transitions are written to); once full it is the row of the FIFO eviction
        cursor, while value eviction (eq. (5)) overwrites other slots, so it is not "the oldest row" there.
        Nothing reads them in staging mode: ``size``, ``sample`` and the pending-row bookkeeping use
        ``_count`` and the trees, and SB3 reads ``pos`` outside its buffers only for
        ``optimize_memory_usage``, which these buffers reject.
        """
        self.full = self._count == self.capacity
        self.pos = (self._fifo_cursor if self.full else self._count) // self.n_envs % self.buffer_size

    # ------------------------------------------------------------------ sampling
    def _prepare_sampling(self) -> None:
        if self._count == 0 and self.n_staged > 0:
            self._flush()
        cfg = self.config
        if self._sample_tree is None or self._count == 0 or not 0.0 < cfg.balance_weight < 1.0:
            return
        mean = self._priority_sum / self._count
        if abs(mean - self._mean_ref) > self.MEAN_DRIFT_TOLERANCE * self._mean_ref or self._mean_ref <= 0.0:
            self._priority_sum = float(self._priority[: self._count].sum())
            self._mean_ref = self._priority_sum / self._count
            self._sample_tree.rebuild(
                self._sampling_weight(self._priority[: self._count], np.arange(self._count))
            )
            self.n_rebuilds += 1

    def _stored_weights(self, indices: np.ndarray) -> np.ndarray | None:
        """Thinning: ``(1 / pi_i)`` over its mean in the ER (self-normalised, mean 1 over the ER)."""
        if self._inverse_admission is None or self._count == 0:
            return None
        return self._inverse_admission[indices] * (self._count / self._inverse_admission_sum)

    def stats(self) -> dict[str, float]:
        """Logging statistics: ``buffer/size``, ``ts_flushes``, ``admitted``, ``evicted``, ``refreshed``,
        ``priority_mean``, ``priority_max``, ``sample_age_mean`` (age in ``add`` calls)."""
        stats = super().stats()
        stats["buffer/ts_flushes"] = float(self.n_flushes)
        stats["buffer/refreshed"] = float(self.n_refreshed)
        return stats
