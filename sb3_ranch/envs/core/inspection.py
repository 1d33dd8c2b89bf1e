"""What a ranch env shows of itself besides the step loop: the pygame frames (``render()``, ``close()``),
the global state of a centralised critic (``state()``) and the scene's drawing primitives for plots
(``scene()``).

:class:`EnvInspection` is a mixin of :class:`~sb3_ranch.envs.core.base.RanchParallelEnv`: it reads the
env's fields declared on it and the scenario hooks ``_task_state`` and ``_render_targets``
(``core/scenario.py``), hands the whole env to the renderer (``core/render.py`` draws it), and keeps no
state but that renderer, built on the first frame.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from sb3_ranch.envs.core.config import WorldConfig
from sb3_ranch.envs.core.entity_view import body_state
from sb3_ranch.envs.core.pasture import Pasture

if TYPE_CHECKING:  # render.py imports pygame, which an env without a render_mode never needs
    from sb3_ranch.envs.core.render import Renderer


class EnvInspection:
    """``render``, ``close``, ``state`` and ``scene`` of a ranch env (module docs)."""

    metadata: ClassVar[dict[str, Any]]
    render_mode: str | None
    pasture: Pasture | None
    world: WorldConfig
    _time_left: float
    _renderer: Renderer | None = None

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            warnings.warn("render() called without a render_mode; pass render_mode=...", stacklevel=2)
            return None
        if self.pasture is None:
            raise RuntimeError("render() needs reset() first")
        if self._renderer is None:
            from sb3_ranch.envs.core.render import Renderer  # lazy: see the TYPE_CHECKING import

            self._renderer = Renderer(self.world.size, self.render_mode, self.metadata["render_fps"])
        return self._renderer.draw(self)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def state(self) -> np.ndarray:
        """Global state in ``state_space``: every body's position and velocity and the time left
        (:func:`~sb3_ranch.envs.core.entity_view.body_state`), then the task's state (targets, their
        flags, the pen: the scenario's docs), clipped to [-1, 1]."""
        p, w = self.pasture, self.world
        bodies = body_state(
            p.robot_pos, p.robot_vel, p.cattle_pos, p.cattle_vel, p.predator_pos, self._time_left,
            w.size, w.robot_max_speed,
        )  # fmt: skip
        return np.clip(np.concatenate([bodies, self._task_state()]), -1.0, 1.0).astype(np.float32)

    def scene(self) -> list[tuple]:
        """The scenario's landmarks now (waypoints, intrusion area, runaway markers, pen) as primitives
        ``("circle", centre, radius, rgb, width)`` / ``("rect", low, high, rgb, width)``, metres and 0-255
        colours: what the renderer draws under the animals, for plots of the same scene."""
        return [
            (kind, *(np.asarray(v, dtype=float).tolist() if isinstance(v, np.ndarray) else v for v in rest))
            for kind, *rest in self._render_targets()
        ]
