"""Fixtures of the buffer tests (helpers: buffer_helpers.py): transitions carrying their own id and TD error.

Every transition gets a unique integer ``id``: ``obs = [id, sigma, 0]``, ``next_obs = [id + 0.5, sigma, 0]``,
``action = id % 5``, ``reward = id``. The TD-error hook returns ``sigma`` (times a settable factor), so a
test controls every priority exactly and can check that each sampled field belongs to the sampled index.
"""

from __future__ import annotations

import pytest
from buffer_helpers import Feeder


@pytest.fixture
def feeder() -> Feeder:
    return Feeder()


@pytest.fixture
def feeder3() -> Feeder:
    return Feeder(n_envs=3)
