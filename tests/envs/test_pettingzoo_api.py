"""PettingZoo's own conformance tests (``pettingzoo.test``) on the three ranch envs, in both action modes."""

from __future__ import annotations

import functools
import importlib
from types import ModuleType, SimpleNamespace

import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
)
from pettingzoo.utils.conversions import parallel_to_aec

from sb3_ranch.envs import TASKS

NUM_CYCLES = 150  # env steps per test: enough to cross predator/breakaway events, fast enough for CI

pytestmark = pytest.mark.parametrize("continuous", [False, True], ids=["discrete", "continuous"])


def with_action_mode(module: ModuleType, continuous: bool) -> SimpleNamespace:
    """The module's ``env`` and ``parallel_env`` constructors with the action mode bound."""
    return SimpleNamespace(
        env=functools.partial(module.env, continuous_actions=continuous),
        parallel_env=functools.partial(module.parallel_env, continuous_actions=continuous),
    )


@pytest.fixture(params=TASKS, name="module")
def fixture_module(request) -> ModuleType:
    """The versioned module (``patrol_v0``, ...) of each task."""
    return importlib.import_module(f"sb3_ranch.envs.{request.param}_v0")


def test_parallel_api(module, continuous):
    parallel_api_test(with_action_mode(module, continuous).parallel_env(), num_cycles=NUM_CYCLES)


def test_aec_api_through_parallel_to_aec(module, continuous):
    api_test(parallel_to_aec(with_action_mode(module, continuous).parallel_env()), num_cycles=NUM_CYCLES)


def test_aec_seed(module, continuous):
    seed_test(with_action_mode(module, continuous).env, num_cycles=NUM_CYCLES)


def test_parallel_seed(module, continuous):
    parallel_seed_test(with_action_mode(module, continuous).parallel_env, num_cycles=NUM_CYCLES)


def test_render(module, continuous):
    render_test(with_action_mode(module, continuous).env)


def test_max_cycles(module, continuous):
    max_cycles_test(with_action_mode(module, continuous))
