"""IDDQN: the paper's improved Double DQN (TS value replay buffer + adaptive target update)."""

from __future__ import annotations

import inspect
import warnings
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule

from sb3_ranch._validation import check_bool, check_range
from sb3_ranch.algos.ddqn import DDQN
from sb3_ranch.algos.iddqn.policies import CnnPolicy, DQNPolicy, MlpPolicy, MultiInputPolicy
from sb3_ranch.algos.target_update import AdaptiveTargetUpdate, AdaptiveTargetUpdateConfig
from sb3_ranch.buffers import TSValueReplayBuffer

SelfIDDQN = TypeVar("SelfIDDQN", bound="IDDQN")

#: Hidden layers of the paper ("the number of nodes in both the first and second hidden layers was 32").
PAPER_NET_ARCH = (32, 32)


class IDDQN(DDQN):
    """
    Improved Double DQN (IDDQN) for ranch robots.

    Paper: "Ranch robot operation optimization method based on improved deep double Q-network algorithm".
    :class:`~sb3_ranch.algos.ddqn.DDQN` (eq. (7)) with

    - the temporary-storage (TS) value replay buffer :class:`~sb3_ranch.buffers.TSValueReplayBuffer`
      (eqs. (3)-(6)) as default replay buffer; it evaluates eq. (3) through :meth:`_td_errors`. Dict
      observations and ``n_steps > 1`` fall back, with a warning, to the buffer SB3 would choose, so those
      SB3 features keep working; ``optimize_memory_usage=True`` is refused at construction (see below);
    - the adaptive target update ("improved parameter update strategy",
      :class:`~sb3_ranch.algos.target_update.AdaptiveTargetUpdate`): the Polyak coefficient ``tau`` follows
      environment complexity and task difficulty within ``[tau_min, tau_max]``; the interval stays
      ``target_update_interval``.

    The TS buffer's mechanism options default to the standard suite's choice, :attr:`mechanism_defaults`
    (docs/replay_buffer.md, "The standard suite"): eq. (4) selects only once a flush would overflow the ER
    (``admit_all_until_full=True``; the paper discards ``1 - admission_ratio`` of every TS from the start)
    and the ER overwrites in FIFO order (``use_value_eviction=False``; the paper evicts by eq. (5)). TS
    staging, eq. (4) admission under memory pressure, balanced sampling (eq. (6)), refresh and the adaptive
    target update stay on. ``replay_buffer_kwargs`` override them key by key; the paper's literal reading
    is the row ``IDDQN-paper`` (every option written out).

    Default hyperparameters are the paper's: gamma 0.9, batch 128, learning rate 0.006, TN learning rate
    (``tau``) 0.01, TN update interval 2, buffer 1e5, hidden layers 32 x 32. The paper does not give
    ``learning_starts``, ``train_freq`` or the exploration schedule; those keep SB3's DQN defaults.

    :param policy: The policy model to use (MlpPolicy, CnnPolicy, ...)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: The learning rate (paper: 0.006), it can be a function
        of the current progress remaining (from 1 to 0)
    :param buffer_size: size of the replay buffer (paper: 1e5)
    :param learning_starts: how many steps of the model to collect transitions for before learning starts
    :param batch_size: Minibatch size for each gradient update (paper: 128)
    :param tau: the soft update coefficient ("Polyak update", between 0 and 1); the paper's "TN learning
        rate" 0.01. With the adaptive rule it is the value at neutral hardness, and ``self.tau`` holds the
        coefficient in force
    :param gamma: the discount factor (paper: 0.9)
    :param train_freq: Update the model every ``train_freq`` steps. Alternatively pass a tuple of frequency
        and unit like ``(5, "step")`` or ``(2, "episode")``.
    :param gradient_steps: How many gradient steps to do after each rollout (see ``train_freq``)
        Set to ``-1`` means to do as many gradient steps as steps done in the environment
        during the rollout.
    :param replay_buffer_class: Replay buffer class to use. ``None``: :class:`TSValueReplayBuffer` (SB3's
        choice for Dict observations, ``n_steps > 1`` or ``optimize_memory_usage``). Pass SB3's
        ``ReplayBuffer`` for the uniform-replay ablation.
    :param replay_buffer_kwargs: Keyword arguments to pass to the replay buffer on creation (the TS buffer's
        hyperparameters and ablation switches ``use_ts_staging``, ``use_value_admission``,
        ``use_value_eviction``, ``use_balanced_sampling``, ``use_refresh``; see docs/replay_buffer.md),
        merged over :attr:`mechanism_defaults` when the buffer is a :class:`TSValueReplayBuffer`.
    :param optimize_memory_usage: Enable a memory efficient variant of the replay buffer. The TS buffer
        cannot share next observations and raises ``ValueError`` for ``True``; pass
        ``replay_buffer_class`` (e.g. SB3's ``ReplayBuffer``: uniform replay) to use it anyway
    :param n_steps: When n_step > 1, uses n-step return (with SB3's NStepReplayBuffer, replacing the TS
        buffer) when updating the Q-value network.
    :param target_update_interval: update the target network every ``target_update_interval``
        transitions (SB3 timesteps, paper: 2), as in SB3: every ``max(interval // n_envs, 1)`` calls of
        ``env.step()`` (logged as ``train/target_update_period``)
    :param exploration_fraction: fraction of entire training period over which the exploration rate is reduced
    :param exploration_initial_eps: initial value of random action probability
    :param exploration_final_eps: final value of random action probability
    :param max_grad_norm: The maximum value for the gradient clipping
    :param adaptive_target_update: adapt ``tau`` to complexity and difficulty (``False``: fixed ``tau``,
        the plain periodic schedule)
    :param target_update_kwargs: fields of :class:`AdaptiveTargetUpdateConfig` (``tau_min``, ``tau_max``,
        ``complexity_weight``, ``failure_weight``, ``td_fast_rate``, ``td_slow_rate``, ``trend_scale``)
    :param env_complexity: environment complexity in [0, 1] for the adaptive rule; ``None``: the env's
        ``complexity`` attribute if it has one, else 0.5
    :param stats_window_size: Window size for the rollout logging, specifying the number of episodes to
        average the reported success rate, mean episode length, and mean reward over (also the window of
        the failure rate of the adaptive target update)
    :param tensorboard_log: the log location for tensorboard (if None, no logging)
    :param policy_kwargs: additional arguments to be passed to the policy on creation; ``net_arch``
        defaults to the paper's ``[32, 32]``
    :param verbose: Verbosity level: 0 for no output, 1 for info messages (such as device or wrappers used),
        2 for debug messages
    :param seed: Seed for the pseudo random generators (also seeds the replay buffer's generator)
    :param device: Device (cpu, cuda, ...) on which the code should be run.
        Setting it to auto, the code will be run on the GPU if possible.
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    #: the TS buffer's options where IDDQN's default differs from the buffer's own (the paper's reading):
    #: the standard suite's choice, which loses to DDQN on none of its tasks (docs/replay_buffer.md)
    mechanism_defaults: ClassVar[Mapping[str, Any]] = MappingProxyType(
        {"admit_all_until_full": True, "use_value_eviction": False}
    )

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": MlpPolicy,
        "CnnPolicy": CnnPolicy,
        "MultiInputPolicy": MultiInputPolicy,
    }

    def __init__(
        self,
        policy: str | type[DQNPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 6e-3,
        buffer_size: int = 100_000,
        learning_starts: int = 100,
        batch_size: int = 128,
        tau: float = 0.01,
        gamma: float = 0.9,
        train_freq: int | tuple[int, str] = 4,
        gradient_steps: int = 1,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        optimize_memory_usage: bool = False,
        n_steps: int = 1,
        target_update_interval: int = 2,
        exploration_fraction: float = 0.1,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        max_grad_norm: float = 10,
        adaptive_target_update: bool = True,
        target_update_kwargs: dict[str, Any] | None = None,
        env_complexity: float | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        check_bool("adaptive_target_update", adaptive_target_update)
        if env_complexity is not None:
            check_range("env_complexity", env_complexity, 0.0, 1.0)
        target_update_config = AdaptiveTargetUpdateConfig.from_kwargs(target_update_kwargs)
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            optimize_memory_usage=optimize_memory_usage,
            n_steps=n_steps,
            target_update_interval=target_update_interval,
            exploration_fraction=exploration_fraction,
            exploration_initial_eps=exploration_initial_eps,
            exploration_final_eps=exploration_final_eps,
            max_grad_norm=max_grad_norm,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs={"net_arch": list(PAPER_NET_ARCH), **(policy_kwargs or {})},
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )
        self.adaptive_target_update = bool(adaptive_target_update)
        self.target_update_kwargs = target_update_kwargs
        self.env_complexity = env_complexity
        self.target_update_rule: AdaptiveTargetUpdate | None = None
        if self.adaptive_target_update:
            complexity = self._environment_complexity() if env_complexity is None else float(env_complexity)
            self.target_update_rule = AdaptiveTargetUpdate(tau, complexity, target_update_config)
        if _init_setup_model:
            self._setup_model()

    def _environment_complexity(self) -> float:
        """The env's ``complexity`` attribute (mean over sub-envs) if it reports one in [0, 1], else 0.5."""
        # has_attr first: a failing get_attr kills SubprocVecEnv workers
        if self.env is None or not self.env.has_attr("complexity"):
            return 0.5
        complexity = float(np.mean(self.env.get_attr("complexity")))
        if not 0.0 <= complexity <= 1.0:
            raise ValueError(f"the environment's complexity must be in [0, 1], got {complexity!r}")
        return complexity

    def _setup_model(self) -> None:
        if self.replay_buffer_class is None:
            self._choose_default_buffer()
        if self.replay_buffer_class is not None and issubclass(self.replay_buffer_class, TSValueReplayBuffer):
            self.replay_buffer_kwargs = {**self.mechanism_defaults, **self.replay_buffer_kwargs}
        super()._setup_model()

    def _choose_default_buffer(self) -> None:
        """Default buffer: the TS buffer, unless an SB3 feature it lacks is asked for (then SB3's choice,
        with a warning). ``optimize_memory_usage=True`` is not such a case: the TS buffer itself refuses it
        with a ``ValueError`` at construction, since silently replacing it by uniform replay would drop
        what makes IDDQN IDDQN for a memory saving."""
        if isinstance(self.observation_space, spaces.Dict):
            reason = "Dict observation spaces"
        elif self.n_steps > 1:
            reason = f"n_steps={self.n_steps} > 1"
        else:
            self.replay_buffer_class = TSValueReplayBuffer
            return
        # SB3 picks DictReplayBuffer / NStepReplayBuffer, both taking ReplayBuffer's arguments
        accepted = set(inspect.signature(ReplayBuffer.__init__).parameters)
        dropped = sorted(set(self.replay_buffer_kwargs) - accepted)
        self.replay_buffer_kwargs = {k: v for k, v in self.replay_buffer_kwargs.items() if k not in dropped}
        warnings.warn(
            f"IDDQN: the TS value replay buffer does not support {reason}; using SB3's default replay buffer "
            f"(uniform replay) instead" + (f", ignoring replay_buffer_kwargs {dropped}" if dropped else ""),
            UserWarning,
            stacklevel=3,
        )

    def _adapt_target_update(self, td_error_abs_mean: float) -> None:
        """Adaptive target update: set ``self.tau`` (used by ``_on_step``'s Polyak update) from the rule."""
        if self.target_update_rule is None:
            return
        failure_rate = 1.0 - float(np.mean(self.ep_success_buffer)) if self.ep_success_buffer else None
        self.tau = self.target_update_rule.observe(td_error_abs_mean, failure_rate)

    def _target_update_stats(self) -> dict[str, float]:
        """DDQN's target-schedule statistics plus the rule's hardness ``h`` (``train/target_hardness``)."""
        stats = super()._target_update_stats()
        if self.target_update_rule is not None:
            stats["train/target_hardness"] = self.target_update_rule.hardness
        return stats

    def learn(
        self: SelfIDDQN,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "IDDQN",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfIDDQN:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )
