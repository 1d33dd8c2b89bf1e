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

from dataclasses import fields

import numpy as np

from sb3_ranch.envs.core.config import HerdConfig
from sb3_ranch.envs.core.herd_kernels import HERD_PARAMS, herd_kernel


def herd_disc(
    rng: np.random.Generator, n_cattle: int, centre: np.ndarray, spacing: float = 1.6
) -> np.ndarray:
    """Initial herd positions: a jittered sunflower disc of ``n_cattle`` bodies around ``centre`` (no
    overlapping bodies), drawn from the env's seeded ``rng``."""
    k = np.arange(n_cattle) + 0.5
    radius = spacing * 0.55 * np.sqrt(k)
    angle = k * np.pi * (3.0 - np.sqrt(5.0)) + rng.uniform(0, 2 * np.pi)
    disc = np.stack([np.cos(angle), np.sin(angle)], axis=1) * radius[:, None]
    return centre + disc + rng.uniform(-0.15, 0.15, (n_cattle, 2))


class Herd:
    """State of the herd model beyond positions and velocities: headings and flight-zone radii.

    After :meth:`velocities`, ``pressure`` ``(n_cattle, n_robots)`` holds how deep each robot is inside
    each animal's (effective) flight zone, in ``[0, 1]``; ``robot_ahead`` marks robots inside the zone
    and in front of the animal's shoulder; ``disturbed`` marks animals with any robot inside their zone.
    The arithmetic runs in the compiled ``herd_kernels.herd_kernel``.

    :param config: behaviour parameters
    :param n_cattle: herd size
    :param n_robots: number of robots
    :param rng: the env's ``np_random``
    """

    def __init__(self, config: HerdConfig, n_cattle: int, n_robots: int, rng: np.random.Generator) -> None:
        self.config = config
        angle = rng.uniform(-np.pi, np.pi, n_cattle)
        self.heading = np.stack([np.cos(angle), np.sin(angle)], axis=1)
        spread = config.flight_zone_spread
        self.flight_radius = config.flight_zone * rng.uniform(1.0 - spread, 1.0 + spread, n_cattle)
        self.pressure = np.zeros((n_cattle, n_robots))
        self.robot_ahead = np.zeros((n_cattle, n_robots), dtype=np.bool_)
        self.disturbed = np.zeros(n_cattle, dtype=np.bool_)
        self._no_runaway = np.zeros(n_cattle, dtype=np.bool_)
        self._no_direction = np.zeros((n_cattle, 2))
        # the step's draws, filled in place: standard_normal(out=) / random(out=) take the generator's draws
        # in the order normal(size=) / random(size) do, without two new arrays per step; the values are the
        # same (normal() returns 0.0 + 1.0 * x: only an exact -0.0 draw, p ~ 2**-53, would differ in sign)
        self._noise, self._graze_u = np.empty((n_cattle, 2)), np.empty(n_cattle)
        values = {f.name: getattr(config, f.name) for f in fields(config)}
        values["blind_cos"] = np.cos(config.blind_spot / 2.0)
        self.params = np.zeros(1, dtype=HERD_PARAMS)  # the kernel's named parameters, one record
        for name in HERD_PARAMS.names:
            self.params[name] = values[name]

    def velocities(
        self,
        pos: np.ndarray,
        vel: np.ndarray,
        robot_pos: np.ndarray,
        rng: np.random.Generator,
        runaway: np.ndarray | None = None,
        runaway_dir: np.ndarray | None = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Velocity command for every animal this step (also updates headings and robot senses).

        :param pos: animal positions ``(N, 2)``
        :param vel: current animal velocities ``(N, 2)`` (what neighbours follow)
        :param robot_pos: robot positions ``(M, 2)``
        :param rng: the env's ``np_random`` (noise directions and grazing draws)
        :param runaway: optional bool mask ``(N,)`` of animals breaking away
        :param runaway_dir: escape directions ``(N, 2)`` (used where ``runaway``)
        :param out: where to write the velocities ``(N, 2)`` (default: a new array)
        :return: the velocities ``(N, 2)`` in m/s (``out``)
        """
        n = len(pos)
        out = np.empty((n, 2)) if out is None else out
        noise, graze_u = self._noise, self._graze_u
        rng.standard_normal(out=noise)
        rng.random(out=graze_u)
        herd_kernel(
            pos,
            vel,
            self.heading,
            self.flight_radius,
            robot_pos,
            noise,
            graze_u,
            self._no_runaway if runaway is None else runaway,
            self._no_direction if runaway_dir is None else runaway_dir,
            self.params,
            out,
            self.pressure,
            self.robot_ahead,
            self.disturbed,
        )
        return out
