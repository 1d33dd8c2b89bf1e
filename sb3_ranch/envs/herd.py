"""Cattle behaviour: the Stroembom et al. (2014) shepherding model with cattle features, vectorised.

Per animal (all animals at once, no Python loop over animals):

- **flight zone**: a robot closer than the animal's flight-zone radius disturbs it; a robot inside the
  **blind spot** behind the animal is only noticed at ``blind_spot_factor`` of that radius;
- a disturbed animal moves at flight speed along the Stroembom heading
  ``h * heading + c * C + rho_a * R_a + rho_s * R_s + balance * B + e * noise`` with the **point of
  balance** term ``B = +heading`` when the robots push from behind the shoulder (the animal walks on) and
  ``B = -heading`` when they stand in front of it (the animal turns back);
- an undisturbed animal with moving neighbours **follows** them (allelomimetic movement, damped);
- any other undisturbed animal **grazes**: it stands still, takes a slow grazing step with probability
  ``graze_move_prob`` per step, and walks back at walking speed toward its neighbours when it has strayed
  farther than ``cohesion_radius`` from the herd centre;
- a **runaway** (interception scenario) walks along its escape direction ignoring the herd until turned.
"""

from __future__ import annotations

import numpy as np

from sb3_ranch.envs.config import HerdConfig


def unit(v: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """Unit vectors along the last axis (zero vectors stay zero)."""
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(norm, eps)


class Herd:
    """State of the herd model beyond positions and velocities: headings and flight-zone radii.

    After :meth:`velocities`, ``pressure`` ``(n_cattle, n_robots)`` holds how deep each robot is inside
    each animal's (effective) flight zone, in ``[0, 1]``; ``robot_ahead`` marks robots inside the zone
    and in front of the animal's shoulder; ``disturbed`` marks animals with any robot inside their zone.

    :param config: behaviour parameters
    :param n_cattle: herd size
    :param rng: the env's ``np_random``
    """

    def __init__(self, config: HerdConfig, n_cattle: int, rng: np.random.Generator) -> None:
        self.config = config
        angle = rng.uniform(-np.pi, np.pi, n_cattle)
        self.heading = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        spread = config.flight_zone_spread
        self.flight_radius = config.flight_zone * rng.uniform(1.0 - spread, 1.0 + spread, n_cattle)
        self.pressure = np.zeros((n_cattle, 0))
        self.robot_ahead = np.zeros((n_cattle, 0), dtype=bool)
        self.disturbed = np.zeros(n_cattle, dtype=bool)

    def sense_robots(self, pos: np.ndarray, robot_pos: np.ndarray) -> np.ndarray:
        """Update ``pressure``, ``robot_ahead``, ``disturbed``; return the robot-repulsion vectors R_s."""
        cfg = self.config
        away = pos[:, None, :] - robot_pos[None, :, :]  # (N, M, 2) from robot to animal
        dist = np.linalg.norm(away, axis=-1)
        toward_robot = -away / np.maximum(dist, 1e-9)[..., None]
        cos_to_robot = np.einsum("nk,nmk->nm", self.heading, toward_robot)
        in_blind_spot = cos_to_robot < -np.cos(cfg.blind_spot / 2.0)
        radius = self.flight_radius[:, None] * np.where(in_blind_spot, cfg.blind_spot_factor, 1.0)
        self.pressure = np.clip(1.0 - dist / radius, 0.0, 1.0)
        inside = self.pressure > 0.0
        self.robot_ahead = inside & (cos_to_robot > 0.0)
        self.disturbed = inside.any(axis=1)
        return unit(np.einsum("nm,nmk->nk", self.pressure, -toward_robot))

    def velocities(
        self,
        pos: np.ndarray,
        vel: np.ndarray,
        robot_pos: np.ndarray,
        rng: np.random.Generator,
        runaway: np.ndarray | None = None,
        runaway_dir: np.ndarray | None = None,
    ) -> np.ndarray:
        """Velocity command for every animal this step.

        :param pos: animal positions ``(N, 2)``
        :param vel: current animal velocities ``(N, 2)`` (what neighbours follow)
        :param robot_pos: robot positions ``(M, 2)``
        :param rng: the env's ``np_random``
        :param runaway: optional bool mask ``(N,)`` of animals breaking away
        :param runaway_dir: escape directions ``(N, 2)`` (used where ``runaway``)
        :return: velocities ``(N, 2)`` in m/s
        """
        cfg = self.config
        n = len(pos)
        r_s = self.sense_robots(pos, robot_pos)
        diff = pos[:, None, :] - pos[None, :, :]
        dist = np.linalg.norm(diff, axis=-1)
        np.fill_diagonal(dist, np.inf)
        close = dist < cfg.repulsion_radius
        r_a = unit(np.einsum("nm,nmk->nk", close / np.maximum(dist, 1e-9), diff))
        k = min(cfg.n_neighbours, n - 1)
        if k > 0:
            nearest = np.argpartition(dist, k - 1, axis=1)[:, :k]
            attraction = unit(pos[nearest].mean(axis=1) - pos)
        else:
            attraction = np.zeros_like(pos)
        noise = unit(rng.normal(size=(n, 2)))
        balance = np.sign(np.einsum("nk,nk->n", self.heading, r_s))[:, None] * self.heading
        flee = unit(
            cfg.inertia * self.heading
            + cfg.attraction * attraction
            + cfg.repulsion * r_a
            + cfg.robot_repulsion * r_s
            + cfg.balance * balance
            + cfg.noise * noise
        )
        strayed = np.linalg.norm(pos - pos.mean(axis=0), axis=1) > cfg.cohesion_radius
        graze = rng.random(n) < cfg.graze_move_prob
        calm_dir = unit(noise + cfg.repulsion * r_a + np.where(strayed[:, None], 3.0 * attraction, 0.0))
        calm_speed = np.where(strayed, cfg.walk_speed, np.where(graze, cfg.graze_speed, 0.0))
        speed_now = np.hypot(vel[:, 0], vel[:, 1])
        moving = (dist < cfg.follow_radius) & (speed_now > cfg.follow_threshold)[None, :]
        n_moving = moving.sum(axis=1)
        follower = (n_moving > 0) & ~self.disturbed
        mean_vel = (moving @ vel) / np.maximum(n_moving, 1)[:, None]
        follow_dir = unit(unit(mean_vel) + 0.5 * attraction + cfg.repulsion * r_a + 0.2 * noise)
        follow_speed = np.minimum(
            cfg.follow_gain * (moving @ speed_now) / np.maximum(n_moving, 1), cfg.walk_speed
        )
        calm_dir = np.where(follower[:, None], follow_dir, calm_dir)
        calm_speed = np.where(follower, np.maximum(follow_speed, calm_speed), calm_speed)
        speed = np.where(self.disturbed, cfg.flight_speed, calm_speed)
        direction = np.where(self.disturbed[:, None], flee, calm_dir)
        if runaway is not None and runaway_dir is not None:
            free = runaway & ~self.disturbed
            direction = np.where(free[:, None], unit(runaway_dir + 0.5 * r_a), direction)
            speed = np.where(free, cfg.walk_speed, speed)
        velocity = direction * speed[:, None]
        walking = speed > 0.0
        self.heading[walking] = unit(velocity[walking])
        return velocity
