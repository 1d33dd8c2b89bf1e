"""Buffer-test helpers (spaces, the Feeder of synthetic transitions, make_ts_buffer), under a name no other
test folder uses, so `from buffer_helpers import ...` cannot pick up another conftest."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from gymnasium import spaces

OBS_SPACE = spaces.Box(-np.inf, np.inf, (3,), np.float32)
ACTION_SPACE = spaces.Discrete(5)


@dataclass
class Feeder:
    """Adds id-carrying transitions to a buffer and plays the algorithm's TD-error hook."""

    n_envs: int = 1
    next_id: int = 0
    td_factor: float = 1.0
    calls: list[np.ndarray] = field(default_factory=list)  # ids passed to the hook, one entry per call

    def add(self, buffer, sigma=0.0, done=False, truncated=False) -> np.ndarray:
        """One ``add`` (one row of ``n_envs`` transitions); returns their ids."""
        ids = np.arange(self.next_id, self.next_id + self.n_envs)
        self.next_id += self.n_envs
        sig = np.broadcast_to(np.asarray(sigma, dtype=np.float32), ids.shape)
        obs = np.stack([ids, sig, np.zeros_like(sig)], axis=1).astype(np.float32)
        next_obs = obs.copy()
        next_obs[:, 0] += 0.5
        dones = np.full(self.n_envs, done, dtype=np.float32)
        infos = [{"TimeLimit.truncated": truncated} for _ in range(self.n_envs)]
        buffer.add(obs, next_obs, ids % 5, ids.astype(np.float32), dones, infos)
        return ids

    def add_many(self, buffer, sigmas) -> np.ndarray:
        return np.concatenate([self.add(buffer, s) for s in sigmas])

    def td_errors(self, samples) -> np.ndarray:
        self.calls.append(samples.observations[:, 0].numpy().astype(np.int64))
        return samples.observations[:, 1].numpy().astype(np.float64) * self.td_factor

    @staticmethod
    def stored_ids(buffer) -> np.ndarray:
        """Ids of the valid ER transitions, by flat index."""
        return buffer.observations[:, :, 0].reshape(-1)[: buffer._count].astype(np.int64)

    @staticmethod
    def check_samples(buffer, samples) -> None:
        """Every field of the batch belongs to the transition at ``samples.indices``."""
        ids = samples.observations[:, 0].numpy()
        flat = buffer.observations[:, :, 0].reshape(-1)
        np.testing.assert_array_equal(ids, flat[samples.indices])
        np.testing.assert_array_equal(samples.next_observations[:, 0].numpy(), ids + 0.5)
        np.testing.assert_array_equal(samples.actions[:, 0].numpy(), ids.astype(np.int64) % 5)
        np.testing.assert_array_equal(samples.rewards[:, 0].numpy(), ids)
        assert samples.weights.shape == (len(ids), 1)
        assert samples.indices.dtype == np.int64


def make_ts_buffer(feeder: Feeder, buffer_size: int = 40, **kwargs):
    """A ``TSValueReplayBuffer`` on the test spaces (seed 0 unless given) with ``feeder``'s TD-error hook."""
    from sb3_ranch.buffers import TSValueReplayBuffer

    kwargs.setdefault("seed", 0)
    buffer = TSValueReplayBuffer(
        buffer_size, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=feeder.n_envs, **kwargs
    )
    buffer.attach_td_error_fn(feeder.td_errors)
    return buffer
