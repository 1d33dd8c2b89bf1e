"""The algorithm registry: every row of the comparison with its SB3 class, hyperparameter file and
description. Nothing else lists rows or algorithms; everything that needs them reads :data:`ALGORITHMS`.

A row's ``name`` is the one spelling a user types and reads: ``sb3-ranch train --algo <name>`` (any case),
a preset's ``algorithms`` and ``hyperparameters`` keys, the run folder ``runs/<task>/<name>/`` and the
report's tables. Its ``hparams_key`` names the file ``zoo_hparams/<key>.yml`` and is the ``--algo`` of
``sb3-ranch zoo`` (rl_zoo3's spelling): :func:`zoo_algorithms` derives rl_zoo3's table from the rows, so
all rows of one file share its class. Adding a row is one :func:`register_algorithm` call, which is how
the shipped rows below are added too. ``sb3-ranch train --help`` lists the rows with their descriptions.

The shipped rows: IDDQN (``sb3_ranch.IDDQN``, ``iddqn.yml``), its one-switch-off ablations ``IDDQN-no-<part>``
and TS-buffer variants (docs/replay_buffer.md, "Variants"); MADDQN (``sb3_ranch.DDQN``, ``ddqn.yml``, Double
DQN with uniform replay); MADQN (SB3 ``DQN``, ``dqn.yml``); ISTD3 (SB3 ``TD3``, ``td3.yml``); MATD3
(``sb3_ranch.MATD3``, ``matd3.yml``, centralised critics); VDN and QMIX (``vdn.yml``, ``qmix.yml``); IPPO (SB3
``PPO``, ``ppo.yml``) and MAPPO (``sb3_ranch.MAPPO``, ``mappo.yml``, a value function of the global state);
PER-DDQN (``sb3_ranch.DDQN``, ``per_ddqn.yml``, proportional PER, a reference the paper did not run); the
scripted Heuristic (``sb3_ranch.envs.heuristics``, no class, no file) and the scripted Greedy and Claim
(``sb3_ranch.envs.scripted``: from each robot's own observation at ``role_hints="none"``, no coordination / a
decentralised rule; docs/environments.md, "The hint ladder"); IDDQN-paper and MADDQN-paper, the paper's
literal settings (:mod:`sb3_ranch.experiments.paper`) with every mechanism option written out
(:data:`PAPER_IDDQN_MECHANISMS`, :data:`PAPER_DDQN_MECHANISMS`). The ``zoo_hparams`` files hold the settings
tuned per task on MADDQN (docs/experiments.md, "Design decisions"; docs/tuning/); the files of VDN, QMIX,
MATD3, IPPO and MAPPO are tuned on their own equal budget (docs/tuning/ctde.md).
How a run's values are layered (class default, file, row, preset, run): docs/experiments.md,
"Hyperparameters: where each value comes from", and ``sb3-ranch train ... --print-config``.

"Multi-agent" here means parameter sharing: one network acts for every robot from that robot's own
observation (``sb3_ranch.envs.make_vec_env``). ISTD3 (independent shared-parameter TD3) is SB3's own TD3
under that sharing: its critics see one robot's observation and action, like its actor. The
centralised-training rows share the actor the same way but train with the team reward on inputs that span
the copy: VDN, QMIX and MATD3 on the joint env (:func:`trains_on_joint_env`), MAPPO with the global state
beside each robot's observation (:func:`trains_with_global_state`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from stable_baselines3 import DQN, PPO, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from sb3_ranch.algos.ddqn import DDQN
from sb3_ranch.algos.iddqn import IDDQN
from sb3_ranch.algos.mappo import MAPPO
from sb3_ranch.algos.matd3 import MATD3
from sb3_ranch.algos.qmix import QMIX
from sb3_ranch.algos.vdn import VDN
from sb3_ranch.experiments.paper import (
    PAPER_DQN_HYPERPARAMETERS,
    PAPER_ENV_KWARGS,
    PAPER_HYPERPARAMETERS,
    PAPER_TD3_HYPERPARAMETERS,
)


@dataclass(frozen=True)
class AlgorithmSpec:
    """One row of the comparison.

    :param name: the row's label in tables, figures and run folders, and its spelling on the command line
        and in presets (matched case-insensitively).
    :param model_class: the SB3 algorithm class, ``None`` for the scripted heuristic.
    :param hparams_key: file stem in ``zoo_hparams/`` (``iddqn`` -> ``iddqn.yml``), also the ``--algo`` of
        ``sb3-ranch zoo``; ``None`` for the heuristic. The file's ``env_kwargs`` also pick the action mode
        (``continuous_actions: true`` for TD3).
    :param overrides: hyperparameters set on top of the file's (merged by
        :func:`sb3_ranch.experiments.hparams.merge_overrides`: nested mappings such as
        ``replay_buffer_kwargs``, where the IDDQN ablation switches live, key by key).
    :param description: one line for the command line's help and the report.
    :param controller: the scripted controller of a row without a class: ``"heuristic"`` (reads the true
        state) or an observation-reading rule of :mod:`sb3_ranch.envs.scripted` (``"greedy"``, ``"claim"``),
        whose ``overrides["env_kwargs"]`` set the level it reads.
    """

    name: str
    model_class: type[BaseAlgorithm] | None
    hparams_key: str | None
    overrides: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    description: str = ""
    controller: str = "heuristic"

    def __post_init__(self) -> None:
        if (self.model_class is None) != (self.hparams_key is None):
            raise ValueError(
                "model_class and hparams_key must both be set (a learner) or both None (heuristic)"
            )
        if self.model_class is not None and not (
            isinstance(self.model_class, type) and issubclass(self.model_class, BaseAlgorithm)
        ):
            raise ValueError(f"model_class must be an SB3 algorithm class, got {self.model_class!r}")

    @property
    def is_heuristic(self) -> bool:
        """True for the scripted controller (nothing to train)."""
        return self.model_class is None


_ROWS: dict[str, AlgorithmSpec] = {}
#: every row by name, in registration order (a read-only view that follows :func:`register_algorithm`).
ALGORITHMS: Mapping[str, AlgorithmSpec] = MappingProxyType(_ROWS)


def register_algorithm(spec: AlgorithmSpec) -> AlgorithmSpec:
    """Add a row to :data:`ALGORITHMS`: the command line, presets, the report and rl_zoo3 then know it.

    :param spec: the row
    :raises ValueError: a name already taken (in any case), or a file already read by another class
    """
    if any(name.lower() == spec.name.lower() for name in _ROWS):
        raise ValueError(f"name: a row called {spec.name!r} exists already (names are case-insensitive)")
    bound = hparams_files().get(spec.hparams_key) if spec.hparams_key is not None else None
    if bound is not None and bound is not spec.model_class:
        raise ValueError(
            f"hparams_key: {spec.hparams_key}.yml is read by {bound.__name__}, not {spec.model_class!r}"
        )
    _ROWS[spec.name] = spec
    return spec


def unregister_algorithm(name: str) -> AlgorithmSpec:
    """Remove the row ``name`` (exact spelling) from :data:`ALGORITHMS` and return it.

    :param name: a registered row
    :raises ValueError: naming the rows when ``name`` is none of them
    """
    if name not in _ROWS:
        raise ValueError(f"name must be one of {list(_ROWS)}, got {name!r}")
    return _ROWS.pop(name)


def get_algorithm(name: str) -> AlgorithmSpec:
    """The comparison row called ``name`` (case-insensitive).

    :param name: a row name such as ``"IDDQN"`` or ``"maddqn"``
    :raises ValueError: naming the allowed rows.
    """
    for key, spec in _ROWS.items():
        if key.lower() == name.lower():
            return spec
    raise ValueError(f"algorithm must be one of {list(_ROWS)}, got {name!r}")


def learner_names() -> list[str]:
    """The rows that train a model (every row but the heuristic), in registration order."""
    return [name for name, spec in _ROWS.items() if not spec.is_heuristic]


def hparams_files() -> dict[str, type[BaseAlgorithm]]:
    """Hyperparameter file stem -> class, in row order: the files of ``zoo_hparams/``."""
    table: dict[str, type[BaseAlgorithm]] = {}
    for spec in _ROWS.values():
        if spec.hparams_key is not None and spec.model_class is not None:
            table.setdefault(spec.hparams_key, spec.model_class)
    return table


def trains_on_joint_env(model_class: type[BaseAlgorithm]) -> bool:
    """VDN, QMIX and MATD3 (and their subclasses) learn from joint transitions: one SB3 env per game copy."""
    return issubclass(model_class, VDN | MATD3)


def trains_with_global_state(model_class: type[BaseAlgorithm]) -> bool:
    """MAPPO (and its subclasses) trains on one SB3 env per robot whose observation holds the copy's
    global state beside the robot's own (:func:`sb3_ranch.algos.mappo.make_robot_state_vec_env`)."""
    return issubclass(model_class, MAPPO)


def zoo_algorithms() -> dict[str, type[BaseAlgorithm]]:
    """The files rl_zoo3 can train (file stem -> class): the ``--algo`` spellings of ``sb3-ranch zoo`` and
    the entries it adds to rl_zoo3's ``ALGOS``. rl_zoo3 builds one plain SB3 env per robot, so the
    learners on the joint env (:func:`trains_on_joint_env`) or with the global state
    (:func:`trains_with_global_state`) are left out; the bridge's search spaces are the off-policy rows'
    (around the paper's values), so the on-policy IPPO is left out too."""
    return {
        key: cls
        for key, cls in hparams_files().items()
        if issubclass(cls, OffPolicyAlgorithm) and not trains_on_joint_env(cls)
    }


def paper_overrides(spec: AlgorithmSpec) -> dict[str, Any]:
    """The paper's hyperparameters for a row: the shared ones, plus the DQN family's or TD3's extras by
    the row's class (the heuristic gets the shared ones, which it ignores, as it does a preset's ``"*"``).

    :param spec: the row
    """
    overrides = dict(PAPER_HYPERPARAMETERS)
    if spec.model_class is not None and issubclass(spec.model_class, DQN):
        overrides.update(PAPER_DQN_HYPERPARAMETERS)
    if spec.model_class is not None and issubclass(spec.model_class, TD3):
        overrides.update(PAPER_TD3_HYPERPARAMETERS)
    return overrides


#: IDDQN's mechanisms as the ``IDDQN-paper`` row reads the paper, every option written out so that a
#: changed class or file default never reaches that row: the TS buffer (K, chi, beta, phi, eta, w, mu, z,
#: epsilon are not given by the paper; docs/replay_buffer.md gives these values and why) and the adaptive
#: target update (``env_complexity: None``: the env's own ``complexity``).
PAPER_IDDQN_MECHANISMS: Mapping[str, Any] = MappingProxyType(
    {
        "replay_buffer_class": "TSValueReplayBuffer",
        "replay_buffer_kwargs": {
            "handle_timeout_termination": True,
            "ts_size": None,  # K: min(256, ER capacity // 4)
            "admission_ratio": 0.7,
            "admission_mode": "eq4",
            "admission_min_probability": 0.1,
            "admission_exponent": 0.6,  # chi, eq. (4)
            "admission_offset": 0.01,  # beta, eq. (4)
            "count_offset": math.e,  # phi, eq. (4)
            "eviction_scale": 1.0,  # eta, eq. (5)
            "eviction_exponent": 1.0,  # w, eq. (5)
            "eviction_offset": 1e-3,  # mu, eq. (5)
            "eviction_fifo_fraction": 0.25,
            "eviction_age_weight": 0.0,  # eq. (5) as the paper has it: no age term
            "balance_weight": 0.5,  # z, eq. (6)
            "balance_epsilon": 0.01,  # epsilon, eq. (6)
            "count_diversified_sampling": False,
            "refresh_size": None,  # K
            "importance_sampling": False,
            "beta0": 0.4,
            "use_ts_staging": True,
            "use_value_admission": True,
            "use_value_eviction": True,
            "use_balanced_sampling": True,
            "use_refresh": True,
            "admit_all_until_full": False,  # eq. (4) applies to every flush, as the paper has it
        },
        "adaptive_target_update": True,
        "target_update_kwargs": {
            "tau_min": None,
            "tau_max": None,
            "complexity_weight": 0.5,
            "failure_weight": 0.5,
            "td_fast_rate": 0.1,
            "td_slow_rate": 0.01,
            "trend_scale": 0.25,
        },
        "env_complexity": None,
    }
)
#: Double DQN's replay as ``MADDQN-paper`` reads the paper: SB3's uniform replay buffer, written out.
PAPER_DDQN_MECHANISMS: Mapping[str, Any] = MappingProxyType(
    {"replay_buffer_class": "ReplayBuffer", "replay_buffer_kwargs": {"handle_timeout_termination": True}}
)


def _paper_row(base: AlgorithmSpec, mechanisms: Mapping[str, Any]) -> AlgorithmSpec:
    overrides = {**paper_overrides(base), "env_kwargs": dict(PAPER_ENV_KWARGS), **mechanisms}
    return AlgorithmSpec(
        name=f"{base.name}-paper",
        model_class=base.model_class,
        hparams_key=base.hparams_key,
        overrides=MappingProxyType(overrides),
        description=f"{base.name} with the paper's literal hyperparameters and rewards",
    )


def _scripted(name: str, what: str) -> AlgorithmSpec:
    """An observation-reading controller of ``sb3_ranch.envs.scripted`` at ``role_hints="none"``."""
    overrides = MappingProxyType({"env_kwargs": {"role_hints": "none"}})
    return AlgorithmSpec(name, None, None, overrides, f"scripted, own observation: {what}", name.lower())


def _iddqn_row(name: str, overrides: dict[str, object], description: str) -> AlgorithmSpec:
    """A row that is IDDQN with ``overrides`` merged key by key onto ``zoo_hparams/iddqn.yml``."""
    return AlgorithmSpec(name, IDDQN, "iddqn", MappingProxyType(overrides), description=description)


def _variant(name: str, buffer_kwargs: dict[str, object], what: str) -> AlgorithmSpec:
    return _iddqn_row(
        f"IDDQN-{name}",
        {"replay_buffer_kwargs": buffer_kwargs},
        f"IDDQN variant (docs/replay_buffer.md, 'Variants'): {what}",
    )


def _ablation(switch: str, *, buffer_switch: bool = True, what: str) -> AlgorithmSpec:
    overrides = {"replay_buffer_kwargs": {switch: False}} if buffer_switch else {switch: False}
    short = switch.removeprefix("use_").removesuffix("_update").replace("_", "-")
    return _iddqn_row(f"IDDQN-no-{short}", overrides, f"IDDQN ablation: {what} switched off")


_IDDQN = AlgorithmSpec("IDDQN", IDDQN, "iddqn", description="improved DDQN of the paper (TS value replay)")
_MADDQN = AlgorithmSpec("MADDQN", DDQN, "ddqn", description="Double DQN, uniform replay, shared policy")
for _spec in (
    _IDDQN,
    _MADDQN,
    AlgorithmSpec("ISTD3", TD3, "td3", description="independent shared-parameter TD3 (SB3 TD3), continuous"),
    AlgorithmSpec("MADQN", DQN, "dqn", description="SB3 DQN, shared policy"),
    AlgorithmSpec("PER-DDQN", DDQN, "per_ddqn", description="Double DQN + prioritized replay"),
    AlgorithmSpec("Heuristic", None, None, description="scripted controller of sb3_ranch.envs.heuristics"),
    _scripted("Greedy", "every robot to its nearest open target (no coordination)"),
    _scripted("Claim", "the nearest open target I am the closest robot to (decentralised)"),
    _ablation("use_ts_staging", what="temporary-storage staging"),
    _ablation("use_value_admission", what="TD-error admission (eq. 4)"),
    _iddqn_row(
        "IDDQN-value-eviction",
        {"replay_buffer_kwargs": {"use_value_eviction": True}},
        "IDDQN ablation: eq. (5) eviction (the paper's) instead of FIFO",
    ),
    _iddqn_row(
        "IDDQN-admit-from-start",
        {"replay_buffer_kwargs": {"admit_all_until_full": False}},
        "IDDQN ablation: eq. (4) admission from the first flush (the paper's), not only once the ER is full",
    ),
    _ablation("use_balanced_sampling", what="balanced sampling (eq. 6)"),
    _ablation("use_refresh", what="TD-error refresh"),
    _ablation("adaptive_target_update", buffer_switch=False, what="adaptive target update"),
    _variant("thinning", {"admission_mode": "thinning"}, "unbiased thinning admission, 1/pi weights"),
    _variant(
        "unbiased",
        {"admission_mode": "thinning", "importance_sampling": True},
        "thinning admission and eq. (6) importance weights",
    ),
    _variant("diversified", {"count_diversified_sampling": True}, "eq. (6) weight / log(phi + m_i)"),
    _variant(
        "admit-when-full-fifo-eviction",
        {"admit_all_until_full": True, "use_value_eviction": False},
        "eq. (4) admission only once the ER is full, FIFO eviction: IDDQN's defaults, written out",
    ),
    _iddqn_row(
        "IDDQN-paper-mechanisms",
        copy.deepcopy(dict(PAPER_IDDQN_MECHANISMS)),
        "IDDQN with the paper's mechanisms (every option written out) on iddqn.yml's hyperparameters",
    ),
    _paper_row(_IDDQN, PAPER_IDDQN_MECHANISMS),
    _paper_row(_MADDQN, PAPER_DDQN_MECHANISMS),
    AlgorithmSpec("VDN", VDN, "vdn", description="value decomposition: team Q = sum of the robots' Q"),
    AlgorithmSpec("QMIX", QMIX, "qmix", description="monotonic mixing of the robots' Q by the state"),
    AlgorithmSpec("MATD3", MATD3, "matd3", description="TD3, centralised critics (all robots' obs, actions)"),
    AlgorithmSpec(
        "IPPO", PPO, "ppo", description="independent PPO (SB3 PPO), shared actor and value function"
    ),
    AlgorithmSpec("MAPPO", MAPPO, "mappo", description="PPO whose value function sees the global state"),
):
    register_algorithm(_spec)
del _spec

#: the paper's rows (hyperparameters, env kwargs and mechanism options) as one mapping per row, for docs
#: and tests: ``PAPER_DQN_SETTINGS`` is what ``IDDQN-paper`` and ``MADDQN-paper`` share.
PAPER_DQN_SETTINGS: Mapping[str, Any] = MappingProxyType(
    {**paper_overrides(_MADDQN), "env_kwargs": dict(PAPER_ENV_KWARGS)}
)

#: the paper's four rows, in the paper's order (its MATD3 is the centralised-critic one).
PAPER_ROWS = ("IDDQN", "MADDQN", "MATD3", "MADQN")
#: the row every other row is tested against.
REFERENCE_ROW = "IDDQN"
