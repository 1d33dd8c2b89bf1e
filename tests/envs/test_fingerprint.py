"""Seeded episodes are bit-identical to the recorded fingerprints (benchmarks/env_fingerprint.json).

The record was made from the env code before the speed work of issue 10; a change that alters any
observation, reward, flag or info of the paper-literal, the tuned (shaped) or the large-herd envs (200
animals, where the herd model searches neighbours on a grid) fails here and must be declared
(``python benchmarks/env_fingerprint.py --write``). Floating-point results depend on numpy, pymunk and
numba, so the test is skipped on other versions than the record's.
"""

from __future__ import annotations

import json
from pathlib import Path

import numba
import numpy as np
import pymunk
import pytest

from sb3_ranch.envs.fingerprint import episode_fingerprints

RECORD = json.loads((Path(__file__).parents[2] / "benchmarks" / "env_fingerprint.json").read_text())
VERSIONS = {"numpy": np.__version__, "pymunk": pymunk.version, "numba": numba.__version__}


@pytest.mark.skipif(RECORD["versions"] != VERSIONS, reason=f"record made with {RECORD['versions']}")
@pytest.mark.parametrize("setting", ["paper", "tuned", "large-herd"])
def test_seeded_episodes_match_the_record(setting):
    recorded = RECORD["fingerprints"][setting]
    current = episode_fingerprints(setting)
    assert current == {key: recorded[key] for key in current}
