"""What a ranch scenario implements: the hooks that ``envs.core.base.RanchParallelEnv`` calls.

A scenario (``patrol/env.py``, ``interception/env.py``, ``herding/env.py``) subclasses
``RanchParallelEnv[TaskEvents]`` and implements the abstract hooks (``abc.abstractmethod``):
``_place_landmarks``, ``_initial_positions``, ``_reset_task``, ``_update_task``, ``_reward_terms``,
``_task_observation``, ``_task_metrics`` and ``_task_load``; optionally ``_configure_task``,
``_runaways``, ``_render_targets`` and, for ``reward_mode="shaped"`` or a role target in the observation,
``_event_terms``, ``_potential`` and ``_role_targets`` (these raise a clear error when a scenario lacks
them). For ``role_hints="local"`` / ``"none"`` (entity slots, no joint assignment): ``_entity_blocks``,
``_entity_observation``, ``coordination_targets`` and, for ``reward_mode="shaped"``, ``_free_event_terms``
and ``_free_potential``; ``_task_state`` is the task's part of ``state()`` at every level. Everything
else (physics, herd, predators, the shared observation part, validation, infos, rendering) is the base's.

The hooks pass one control step's events on instead of leaving them behind: ``_update_task`` returns
the scenario's ``TaskEvents`` (waypoints reached, runaways turned, ...), which the step hands to
``_reward_terms`` or ``_event_terms`` of the same control step. What they keep on ``self`` is the
episode's state (landmarks, visited waypoints, success), which observations and infos read too.

In ``reset`` the hooks run in this order: ``_place_landmarks``, ``_initial_positions`` (then the base
builds the pasture, herd and predators), ``_reset_task``; in every control step of ``step``:
``_runaways`` (before the herd moves), ``_update_task``, then ``_reward_terms`` or ``_event_terms``.
"""

from __future__ import annotations

import abc
from collections.abc import Mapping
from typing import Any, Generic, TypeVar

import numpy as np

from sb3_ranch.envs.core.entity_obs import Block

#: what a scenario's ``_update_task`` returns for its reward hooks (a small NamedTuple, or None)
TaskEvents = TypeVar("TaskEvents")


def team_value(n_robots: int, value: float) -> np.ndarray:
    """``(n_robots,)`` float64, ``value`` for every robot (a team event's term): ``np.full`` without its
    Python layer (~1 us a call, several calls per control step), the same bits (``-0.0`` too)."""
    out = np.empty(n_robots)
    out.fill(value)
    return out


class TermSums:
    """One decision's reward terms, each summed over the decision's control steps in step order: the
    per-step arrays of every term added as numpy adds them one by one (the same bits), in one
    ``(n_terms, n_robots)`` array, so a control step costs one add instead of one per term."""

    def __init__(self) -> None:
        self._names: list[str] = []
        self._sums: np.ndarray | None = None

    def add(self, terms: Mapping[str, Any]) -> None:
        """Add one control step's terms (name -> ``(n_robots,)`` values; the same names every step)."""
        if self._sums is None:
            self._names, self._sums = list(terms), np.array(list(terms.values()), dtype=np.float64)
            return
        if list(terms) != self._names:
            raise ValueError(f"reward terms changed within a decision: {list(terms)} after {self._names}")
        self._sums += np.array(list(terms.values()))

    def lists(self) -> dict[str, list[float]]:
        """The sums by term name as Python floats per robot."""
        rows = [] if self._sums is None else self._sums.tolist()
        return dict(zip(self._names, rows, strict=True))


class ScenarioHooks(abc.ABC, Generic[TaskEvents]):
    """The scenario's part of a ranch env (module docs); ``RanchParallelEnv`` is the rest."""

    n_predators: int = 0
    task_obs_dim: int = 0
    task_state_dim: int = 0  # length of _task_state()

    def _configure_task(self, **task_kwargs: Any) -> None:
        """Validate and store the scenario's own arguments (and set ``task_obs_dim``, ``task_state_dim``)."""
        if task_kwargs:
            raise TypeError(f"unexpected arguments {sorted(task_kwargs)}")

    @abc.abstractmethod
    def _task_load(self) -> float:
        """Targets the team must serve at once (waypoints and predators, runaways, groups of animals)."""

    @abc.abstractmethod
    def _place_landmarks(self) -> None:
        """Draw the episode's landmarks (waypoints, pen, intrusion area) from ``np_random``; first in
        ``reset``, before the bodies are placed."""

    @abc.abstractmethod
    def _initial_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial robot ``(n_robots, 2)`` and cattle ``(n_cattle, 2)`` positions (m), from ``np_random``."""

    @abc.abstractmethod
    def _reset_task(self) -> None:
        """Reset the scenario's episode state; the pasture, herd and predators exist already."""

    def _runaways(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Runaway mask and escape directions for the herd model (interception only)."""
        return None, None

    @abc.abstractmethod
    def _update_task(self) -> TaskEvents:
        """Advance the task after a control step (targets reached, success, failure) and return the step's
        events, which the step passes to :meth:`_reward_terms` or :meth:`_event_terms`."""

    @abc.abstractmethod
    def _reward_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: TaskEvents
    ) -> dict[str, np.ndarray]:
        """``reward_mode="paper"``: the scenario's reward terms of one control step, ``(n_robots,)`` each.

        :param command: the velocity commands ``(n_robots, 2)`` of the step
        :param step_length: each robot's distance moved in the step (m)
        :param events: what :meth:`_update_task` returned for the step
        """

    def _event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: TaskEvents
    ) -> dict[str, np.ndarray]:
        """``reward_mode="shaped"``: the task events of one control step (targets reached, success,
        failure), ``(n_robots,)`` each; zero for a robot that idles in a state where nothing happens.
        Arguments as :meth:`_reward_terms`."""
        raise NotImplementedError(f"{type(self).__name__} has no reward_mode='shaped'")

    def _potential(self) -> np.ndarray:
        """``reward_mode="shaped"``: ``Phi(s) >= 0`` per robot ``(n_robots,)``, so that an idle robot's
        shaping ``(gamma - 1) * Phi`` is never positive."""
        raise NotImplementedError(f"{type(self).__name__} has no reward_mode='shaped'")

    def _role_targets(self) -> np.ndarray:
        """``(n_robots, 2)``: the point each robot is assigned to now (``obs_role_target``, shaping)."""
        raise NotImplementedError(f"{type(self).__name__} has no role targets")

    # ---- role_hints="local" / "none": no joint assignment anywhere
    @abc.abstractmethod
    def _entity_blocks(self, local: bool) -> list[Block]:
        """The scenario's observation blocks after the shared ones (and with ``local`` its local features)."""

    @abc.abstractmethod
    def _entity_observation(self, views: dict[str, np.ndarray]) -> None:
        """Write the scenario's blocks; ``views`` maps every block name (the shared ones already written)
        to its ``(n_robots, n_slots, n_features)`` view of the observation buffer."""

    def _free_event_terms(
        self, command: np.ndarray, step_length: np.ndarray, events: TaskEvents
    ) -> dict[str, np.ndarray]:
        """``reward_mode="shaped"`` at the entity levels: events credited to the robot that caused them (or
        the team's success and failure), with no joint assignment. Arguments as :meth:`_reward_terms`."""
        raise NotImplementedError(f"{type(self).__name__} has no reward_mode='shaped'")

    def _free_potential(self) -> np.ndarray:
        """``reward_mode="shaped"`` at the entity levels: an assignment-free ``Phi(s) >= 0`` per robot."""
        raise NotImplementedError(f"{type(self).__name__} has no reward_mode='shaped'")

    @abc.abstractmethod
    def coordination_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The targets robots should split between them now, ``(n_targets, 2)`` points (m) and an
        ``(n_targets,)`` open mask: what the coordination metric scores (``core/coverage.py``)."""

    @abc.abstractmethod
    def _task_state(self) -> np.ndarray:
        """The task's part of ``state()`` (``(task_state_dim,)``, scaled to [-1, 1])."""

    @abc.abstractmethod
    def _task_observation(self, out: np.ndarray) -> None:
        """Write the scenario block of the observations into ``out`` ``(n_robots, task_obs_dim)``."""

    @abc.abstractmethod
    def _task_metrics(self) -> dict[str, Any]:
        """The scenario's end-of-episode infos (``coverage``, ``animals_escaped``, ...)."""

    def _render_targets(self) -> list[tuple]:
        """Scenario drawing primitives: ``("circle", centre, radius, rgb, width)`` or ``("rect", ...)``."""
        return []
