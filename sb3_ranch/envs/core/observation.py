"""The observation rows of a ranch env: their layout, the shared part written into them, the clip to [-1, 1].

Two layouts, by the hint level (``core/hints.py``). The hinted levels (``direction``, ``target``,
``paper``) have fixed columns: the shared part (``obs_kernels.observe_kernel``, layout in
docs/environments.md), the scenario's block (``task_obs_dim`` columns), the role target of the level
(:data:`ROLE_COLUMNS`) and the one-hot robot index. The entity levels (``local``, ``none``) have named
blocks (``ObsLayout``): the shared blocks (``entity_view.common_blocks``), the scenario's, the index.
:class:`ObservationRows` writes the shared part and the role target; the env writes the scenario's part
through its hooks into the columns or block views handed out here.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.core.config import WorldConfig
from sb3_ranch.envs.core.entity_obs import Block, ObsLayout
from sb3_ranch.envs.core.entity_view import agent_id_block, common_blocks, common_blocks_kernel
from sb3_ranch.envs.core.obs_kernels import clip_obs_kernel, observe_kernel, target_obs_kernel
from sb3_ranch.envs.core.pasture import Pasture

ROLE_OBS_DIM = 3  # assigned target: relative position (2) / world size, distance / world size
ROLE_DIRECTION_DIM = 2  # unit vector toward the assigned target (obs_role_direction)
ROLE_COLUMNS = {"direction": ROLE_OBS_DIM + ROLE_DIRECTION_DIM, "target": ROLE_OBS_DIM}  # per role_hints


class ObservationRows:
    """The ``(n_robots, dim)`` float64 rows one observation is written into, and their layout (module docs).

    :param n_robots: robots of the team, one row each
    :param k_nearest: animals listed one by one (already capped at the herd size)
    :param role_hints: the resolved hint level (``core/hints.py``)
    :param obs_agent_id: end each row with the one-hot robot index (constant: written once, here)
    :param task_obs_dim: width of the scenario's block at the hinted levels
    :param entity_blocks: the scenario's blocks at the entity levels; ``None`` at the hinted levels
    """

    def __init__(
        self,
        n_robots: int,
        k_nearest: int,
        role_hints: str,
        obs_agent_id: bool,
        task_obs_dim: int,
        entity_blocks: list[Block] | None,
    ) -> None:
        m = n_robots
        self.k_nearest = k_nearest
        self.layout: ObsLayout | None = None  # the entity levels' named blocks
        self.role_columns: slice | None = None  # the hinted levels' role target (levels that have one)
        self.task_columns: slice | None = None  # the hinted levels' scenario block
        if entity_blocks is not None:
            agent_id = [agent_id_block(m)] if obs_agent_id else []
            self.layout = ObsLayout([*common_blocks(m, k_nearest), *entity_blocks, *agent_id])
            dim = self.layout.dim
        else:
            # observe_kernel's columns: self 5, each teammate 4, herd 5, each listed animal 4
            shared = 5 + 4 * (m - 1) + 5 + 4 * k_nearest
            self.task_columns = slice(shared, shared + task_obs_dim)
            role_dim = ROLE_COLUMNS.get(role_hints, 0)
            if role_dim:
                self.role_columns = slice(self.task_columns.stop, self.task_columns.stop + role_dim)
            dim = self.task_columns.stop + role_dim + m * obs_agent_id
        self.rows = np.zeros((m, dim))
        if obs_agent_id:
            self.rows[:, dim - m :] = np.eye(m)  # constant: never overwritten
        # block name -> (n_robots, n_slots, n_features) view of the rows
        blocks = [] if self.layout is None else self.layout.blocks
        self.views = {block.name: self.layout.view(self.rows, block.name) for block in blocks}

    @property
    def dim(self) -> int:
        """Length of one robot's observation."""
        return self.rows.shape[1]

    def write_shared_blocks(
        self, pasture: Pasture, herd_centre: np.ndarray, time_left: float, world: WorldConfig
    ) -> dict[str, np.ndarray]:
        """Entity levels: write the shared blocks; return every block's view (the scenario writes its own)."""
        p, views = pasture, self.views
        common_blocks_kernel(
            views["self"][:, 0], views["teammates"], views["herd"][:, 0], views["cattle"],
            p.robot_pos, p.robot_vel, p.cattle_pos, p.cattle_vel, herd_centre, time_left,
            world.size, world.robot_max_speed,
        )  # fmt: skip
        return views

    def write_shared_columns(self, pasture: Pasture, time_left: float, world: WorldConfig) -> np.ndarray:
        """Hinted levels: write the shared columns; return the rows (the scenario's block is
        ``task_columns``)."""
        p = pasture
        observe_kernel(
            p.robot_pos, p.robot_vel, p.cattle_pos, p.cattle_vel, time_left, world.size,
            world.robot_max_speed, self.k_nearest, self.rows,
        )  # fmt: skip
        return self.rows

    def write_role_targets(self, targets: np.ndarray, robot_pos: np.ndarray, size: float) -> None:
        """Hinted levels with a role target: write each robot's assigned point (``targets``,
        ``(n_robots, 2)``)."""
        target_obs_kernel(targets, robot_pos, size, self.rows[:, self.role_columns])

    def clipped(self) -> np.ndarray:
        """The rows clipped to [-1, 1] (in place) and returned as new float32 rows."""
        obs = np.empty(self.rows.shape, np.float32)
        clip_obs_kernel(self.rows, obs)  # np.minimum(out, 1, out=out); np.maximum(out, -1, out=obs)
        return obs
