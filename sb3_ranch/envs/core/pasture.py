"""The pasture core: a pymunk world in metres and seconds.

The square pasture ``[0, size]^2`` is closed by four static fence segments. Robots and cattle are dynamic
circles that collide with each other and with the fences; predators are sensor circles (they pass through
everything and only their positions matter). All bodies are read and written at once per control step
through ``pymunk.batch`` (one read of positions + velocities, one write of velocities), so the cost of a
step does not grow with per-body Python attribute access.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as batch

from sb3_ranch.envs.core.config import WorldConfig

ROBOT, CATTLE, FENCE, PREDATOR = 1, 2, 3, 4
_READ = batch.BodyFields.POSITION | batch.BodyFields.VELOCITY
_WRITE_VELOCITY = batch.BodyFields.VELOCITY


def parked_position(index: int) -> tuple[float, float]:
    """Where an inactive predator waits: outside the pasture, below its lower fence."""
    return (-5.0 - 3.0 * index, -10.0)


class Pasture:
    """A pymunk space with ``n_robots`` robots, ``n_cattle`` animals and ``n_predators`` predators.

    Body state is exposed as numpy views refreshed after every :meth:`step`: ``robot_pos``, ``robot_vel``
    (``(n_robots, 2)``), ``cattle_pos``, ``cattle_vel``, ``predator_pos``. ``step_collisions[i]`` counts the
    contacts robot ``i`` started (with robots, cattle or fences) during the last step.

    :param world: world configuration
    :param robot_pos: initial robot positions ``(n_robots, 2)``
    :param cattle_pos: initial animal positions ``(n_cattle, 2)``
    :param n_predators: number of predator bodies (parked outside the pasture until placed)
    """

    def __init__(
        self, world: WorldConfig, robot_pos: np.ndarray, cattle_pos: np.ndarray, n_predators: int
    ) -> None:
        self.world = world
        self.n_robots, self.n_cattle, self.n_predators = len(robot_pos), len(cattle_pos), n_predators
        kinds = [ROBOT] * self.n_robots + [CATTLE] * self.n_cattle + [PREDATOR] * n_predators
        self._bodies = [pymunk.Body(1.0, float("inf")) for _ in kinds]  # unit mass, never turn
        self._circles = [self._make_circle(self._bodies[i], kind, i) for i, kind in enumerate(kinds)]
        self.step_collisions = np.zeros(self.n_robots, dtype=np.int64)
        self._read_buffer = batch.Buffer()
        self.space: pymunk.Space | None = None
        self.reset(robot_pos, cattle_pos)
        # one velocity row per batch row; the rows are the same in every space reset() builds
        self._velocity_out = np.zeros((self._batch_rows(), 2))
        self._write_buffer = batch.Buffer()
        self._write_buffer.set_float_buf(self._velocity_out)
        # its rows of our bodies: the velocities the next step() applies, written there by the env's robot,
        # herd and predator models (no copy per step)
        m, n, k = self.n_robots, self.n_cattle, n_predators
        self.next_robot_vel = self._velocity_out[:m]
        self.next_cattle_vel = self._velocity_out[m : m + n]
        self.next_predator_vel = self._velocity_out[m + n : m + n + k]

    def reset(self, robot_pos: np.ndarray, cattle_pos: np.ndarray) -> None:
        """Start over: the same bodies, at rest at these positions, in a new pymunk space.

        The state is that of a newly built ``Pasture`` (a fresh space numbers its shapes from zero and
        holds no contacts), so episodes do not depend on what came before; keeping the bodies saves
        building them again and leaves no cyclic garbage for Python's collector (every pymunk body and
        shape holds a handle to itself, so a dropped space lingers until a full collection, which then
        walks all of them: at 200 animals that cost more than a step of the herd model per env step).

        :param robot_pos: robot positions ``(n_robots, 2)``
        :param cattle_pos: animal positions ``(n_cattle, 2)``
        """
        if len(robot_pos) != self.n_robots or len(cattle_pos) != self.n_cattle:
            raise ValueError(
                f"Pasture.reset needs {self.n_robots} robot and {self.n_cattle} animal positions, got "
                f"{len(robot_pos)} and {len(cattle_pos)}"
            )
        if self.space is not None:
            self.space.remove(*self._circles, *self._bodies)
        self.space = pymunk.Space()
        self._add_fences()
        positions = [*robot_pos, *cattle_pos, *(parked_position(k) for k in range(self.n_predators))]
        for body, shape, pos in zip(self._bodies, self._circles, positions, strict=True):
            body.velocity = body.force = (0.0, 0.0)
            body.angular_velocity = body.torque = 0.0
            # the contact solver leaves a position correction (v_bias, w_bias) for the next step: a zero
            # time step applies nothing of it and clears it, as in a new body
            pymunk.Body.update_position(body, 0.0)
            body.angle = 0.0
            body.position = (float(pos[0]), float(pos[1]))
            self.space.add(body, shape)
        self.step_collisions[:] = 0
        self.space.on_collision(ROBOT, ROBOT, begin=self._count_robot_robot)
        self.space.on_collision(ROBOT, CATTLE, begin=self._count_robot_other)
        self.space.on_collision(ROBOT, FENCE, begin=self._count_robot_other)
        self._read_state()

    def _add_fences(self) -> None:
        s, r = self.world.size, self.world.fence_radius
        corners = [(0.0, 0.0), (s, 0.0), (s, s), (0.0, s)]
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            # Centre the fence outside the pasture so its inner face lies exactly on the boundary.
            shift = np.array([[0.0, -r], [r, 0.0], [0.0, r], [-r, 0.0]])[corners.index(a)]
            seg = pymunk.Segment(self.space.static_body, tuple(a + shift), tuple(b + shift), r)
            seg.collision_type = FENCE
            seg.elasticity, seg.friction = 0.0, 0.0
            self.space.add(seg)

    def _make_circle(self, body: pymunk.Body, kind: int, index: int) -> pymunk.Circle:
        """The circle of ``body`` (``index`` counts all circles; robots come first)."""
        radius = {ROBOT: self.world.robot_radius, CATTLE: self.world.cattle_radius}.get(
            kind, self.world.predator_radius
        )
        shape = pymunk.Circle(body, radius)  # elasticity and friction stay at pymunk's default 0
        shape.collision_type = kind
        if kind == PREDATOR:
            shape.sensor = True
        if kind == ROBOT:
            shape.robot_index = index
        return shape

    def _count_robot_robot(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: dict) -> None:
        for shape in arbiter.shapes:
            self.step_collisions[shape.robot_index] += 1

    def _count_robot_other(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: dict) -> None:
        self.step_collisions[arbiter.shapes[0].robot_index] += 1

    def _batch_rows(self) -> int:
        """How many rows ``pymunk.batch`` reads and writes; ours must come first, in the order they were
        added (pymunk's native body order)."""
        ids = batch.Buffer()
        batch.get_space_bodies(self.space, batch.BodyFields.BODY_ID, ids)
        rows = np.frombuffer(ids.int_buf(), np.uintp)
        if not np.array_equal(rows[: len(self._bodies)], [body.id for body in self._bodies]):
            raise RuntimeError("pymunk.batch body order differs from insertion order")
        return len(rows)

    def _read_state(self) -> None:
        self._read_buffer.clear()
        batch.get_space_bodies(self.space, _READ, self._read_buffer)
        state = np.frombuffer(self._read_buffer.float_buf(), dtype=np.float64).reshape(-1, 4).copy()
        m, n = self.n_robots, self.n_cattle
        self.robot_pos, self.robot_vel = state[:m, :2], state[:m, 2:]
        self.cattle_pos, self.cattle_vel = state[m : m + n, :2], state[m : m + n, 2:]
        self.predator_pos = state[m + n : m + n + self.n_predators, :2]

    def place_predator(self, index: int, pos: np.ndarray | tuple[float, float]) -> None:
        """Move predator ``index`` to ``pos`` (spawn at the fence, or park outside the pasture)."""
        body = self._bodies[self.n_robots + self.n_cattle + index]
        body.position = (float(pos[0]), float(pos[1]))
        self.predator_pos[index] = pos

    def set_positions(
        self, robot_pos: np.ndarray | None = None, cattle_pos: np.ndarray | None = None
    ) -> None:
        """Teleport robots and/or animals (tests, scripted scenes); one body write each, not a hot path."""
        for offset, new in ((0, robot_pos), (self.n_robots, cattle_pos)):
            if new is not None:
                bodies = self._bodies[offset : offset + len(new)]
                for body, pos in zip(bodies, np.asarray(new, float), strict=True):
                    body.position = (float(pos[0]), float(pos[1]))
        self._read_state()

    def step(self) -> None:
        """Write the velocities of ``next_robot_vel``, ``next_cattle_vel`` and ``next_predator_vel`` (m/s; the
        caller fills them), advance the world by ``dt`` and read the new state."""
        batch.set_space_bodies(self.space, _WRITE_VELOCITY, self._write_buffer)
        self.step_collisions[:] = 0
        h = self.world.dt / self.world.substeps
        for _ in range(self.world.substeps):
            self.space.step(h)
        self._read_state()
