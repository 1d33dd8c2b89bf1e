"""Validated configuration of :class:`~sb3_ranch.buffers.TSValueReplayBuffer` (paper symbols in comments).

The paper gives no values for K, chi, beta, phi, eta, w, mu, z or epsilon; the defaults and their reasons
are listed in docs/replay_buffer.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sb3_ranch._validation import check_bool, check_range

#: TS capacity used when ``ts_size`` is None (capped at a quarter of the ER capacity).
DEFAULT_TS_SIZE = 256

#: admission rules: the paper's eq. (4) draw of ``round(ratio K)`` (default), or unbiased thinning
ADMISSION_MODES = ("eq4", "thinning")

_SWITCHES = (
    "use_ts_staging",
    "use_value_admission",
    "use_value_eviction",
    "use_balanced_sampling",
    "use_refresh",
)


@dataclass(frozen=True)
class TSValueConfig:
    """Hyperparameters of the temporary-storage value replay buffer.

    :param ts_size: K, capacity of the TS unit in transitions (None: ``min(256, capacity // 4)``, at least 1).
    :param admission_ratio: fraction of each full TS admitted to the ER ("0.7 times"), in (0, 1] (thinning:
        the expected fraction).
    :param admission_mode: ``"eq4"`` (the paper: ``round(ratio K)`` drawn without replacement by eq. (4)) or
        ``"thinning"`` (variant: each staged transition admitted independently with the known probability
        ``pi_i = clip(c y_i, pi_min, 1)``, ``sum pi = ratio K``; ``1 / pi_i`` weighs its loss).
    :param admit_all_until_full: admit every staged transition while the ER has room for all of them, so
        eq. (4) (or thinning) selects only once something must make way (off: the paper, which discards
        ``1 - admission_ratio`` of every TS from the start).
    :param admission_min_probability: ``pi_min`` of thinning, in (0, admission_ratio]; caps ``1 / pi`` at
        ``1 / pi_min``.
    :param admission_exponent: chi of eq. (4), >= 0.
    :param admission_offset: beta of eq. (4), >= 0 (keeps a zero TD error at a positive priority).
    :param count_offset: phi of eq. (4), > 1 (so that ``log(phi + m_i) > 0`` also for ``m_i = 0``).
    :param eviction_scale: eta of eq. (5), >= 0 (0: uniform eviction).
    :param eviction_exponent: w of eq. (5), >= 0.
    :param eviction_offset: mu of eq. (5), >= 0.
    :param eviction_fifo_fraction: share of each flush's evictions taken in FIFO order (age guard), [0, 1].
    :param eviction_age_weight: lambda, repair of eq. (5): ``lambda * age / L`` is added to its log-numerator
        (age in ``add`` calls, ``L = capacity / n_envs`` the age at which FIFO overwrites), so a transition
        one FIFO lifetime older is ``e^lambda`` times likelier to make way, >= 0 (0: the paper's eq. (5)).
    :param balance_weight: z of eq. (6), in [0, 1] (1: proportional to priority, 0: uniform).
    :param balance_epsilon: epsilon of eq. (6), > 0.
    :param count_diversified_sampling: variant: divide eq. (6)'s sampling weight by ``log(phi + m_i)``, so
        the selection counts ``m_i`` spread training batches over less-trained transitions (off: the paper,
        where ``m_i`` only enters the refresh draw).
    :param refresh_size: ER transitions re-evaluated per flush (None: K), >= 1.
    :param importance_sampling: return PER-style IS weights (off: the paper has none).
    :param beta0: initial IS exponent in [0, 1], annealed to 1.
    :param use_ts_staging: stage new transitions in the TS (off: write straight to the ER).
    :param use_value_admission: admit by eq. (4) (off: admit every staged transition).
    :param use_value_eviction: evict by eq. (5) (off: FIFO).
    :param use_balanced_sampling: sample by eq. (6) (off: uniform).
    :param use_refresh: re-evaluate ER samples drawn by eq. (4) at each flush.
    """

    ts_size: int | None = None  # K
    admission_ratio: float = 0.7
    admission_mode: str = "eq4"
    admit_all_until_full: bool = False
    admission_min_probability: float = 0.1  # pi_min of thinning (not in the paper)
    admission_exponent: float = 0.6  # chi, eq. (4)
    admission_offset: float = 0.01  # beta, eq. (4)
    count_offset: float = math.e  # phi, eq. (4)
    eviction_scale: float = 1.0  # eta, eq. (5)
    eviction_exponent: float = 1.0  # w, eq. (5)
    eviction_offset: float = 1e-3  # mu, eq. (5)
    eviction_fifo_fraction: float = 0.25
    eviction_age_weight: float = 0.0  # lambda, repair of eq. (5) (not in the paper)
    balance_weight: float = 0.5  # z, eq. (6)
    balance_epsilon: float = 0.01  # epsilon, eq. (6)
    count_diversified_sampling: bool = False  # variant (not in the paper)
    refresh_size: int | None = None
    importance_sampling: bool = False
    beta0: float = 0.4
    use_ts_staging: bool = True
    use_value_admission: bool = True
    use_value_eviction: bool = True
    use_balanced_sampling: bool = True
    use_refresh: bool = True

    def __post_init__(self) -> None:
        if self.ts_size is not None:
            check_range("ts_size", self.ts_size, 1, np.inf, integer=True)
        check_range("admission_ratio", self.admission_ratio, 0.0, 1.0, low_open=True)
        if self.admission_mode not in ADMISSION_MODES:
            raise ValueError(f"admission_mode must be one of {ADMISSION_MODES}, got {self.admission_mode!r}")
        check_range("admission_min_probability", self.admission_min_probability, 0.0, 1.0, low_open=True)
        if self.thinning and self.admission_min_probability > self.admission_ratio:
            raise ValueError(
                f"admission_min_probability must be in (0, admission_ratio={self.admission_ratio}] with "
                f"admission_mode='thinning', got {self.admission_min_probability!r}"
            )
        check_range("admission_exponent", self.admission_exponent, 0.0, np.inf)
        check_range("admission_offset", self.admission_offset, 0.0, np.inf)
        check_range("count_offset", self.count_offset, 1.0, np.inf, low_open=True)
        check_range("eviction_scale", self.eviction_scale, 0.0, np.inf)
        check_range("eviction_exponent", self.eviction_exponent, 0.0, np.inf)
        check_range("eviction_offset", self.eviction_offset, 0.0, np.inf)
        check_range("eviction_fifo_fraction", self.eviction_fifo_fraction, 0.0, 1.0)
        check_range("eviction_age_weight", self.eviction_age_weight, 0.0, np.inf)
        check_range("balance_weight", self.balance_weight, 0.0, 1.0)
        check_range("balance_epsilon", self.balance_epsilon, 0.0, np.inf, low_open=True)
        if self.refresh_size is not None:
            check_range("refresh_size", self.refresh_size, 1, np.inf, integer=True)
        check_bool("importance_sampling", self.importance_sampling)
        check_bool("count_diversified_sampling", self.count_diversified_sampling)
        check_bool("admit_all_until_full", self.admit_all_until_full)
        check_range("beta0", self.beta0, 0.0, 1.0)
        for name in _SWITCHES:
            check_bool(name, getattr(self, name))

    @property
    def thinning(self) -> bool:
        """Whether admission is unbiased thinning (staging and value admission on, mode ``"thinning"``)."""
        return self.admission_mode == "thinning" and self.use_ts_staging and self.use_value_admission

    @property
    def needs_td_errors(self) -> bool:
        """Whether any mechanism reads TD errors (else new transitions just get the maximum priority)."""
        return (
            self.use_value_admission
            or self.use_value_eviction
            or self.use_balanced_sampling
            or self.use_refresh
        )

    def resolved_ts_size(self, capacity: int) -> int:
        """K for an ER of ``capacity`` transitions: ``ts_size`` (must fit) or ``min(256, capacity // 4)``."""
        if self.ts_size is None:
            return max(1, min(DEFAULT_TS_SIZE, capacity // 4))
        check_range("ts_size", self.ts_size, 1, capacity, integer=True)
        return int(self.ts_size)
