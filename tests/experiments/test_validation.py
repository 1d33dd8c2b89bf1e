"""The shared argument checks (``sb3_ranch._validation``): one rule for bools, integers and numbers, used
by the hyperparameter loader too, whose env-kwarg ranges are the env's own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sb3_ranch._validation import check_bool, check_range, is_integer, is_number
from sb3_ranch.experiments.hparams import HyperparamError, load_entry


def test_numpy_scalars_count_like_python_ones_and_bools_never_as_numbers():
    assert is_integer(3) and is_integer(np.int64(3)) and is_integer(np.uint8(3))
    assert not is_integer(True) and not is_integer(np.bool_(True)) and not is_integer(3.0)
    assert is_number(np.float32(0.5)) and is_number(np.int64(2)) and not is_number(False)
    check_range("k", np.int64(4), 1, 10, integer=True)
    check_range("x", np.float64(0.5), 0.0, 1.0, low_open=True)
    check_bool("flag", np.bool_(False))


@pytest.mark.parametrize(
    ("value", "kwargs", "message"),
    [
        (12, {"low": 1, "high": 10, "integer": True}, r"n must be an integer in \[1, 10\], got 12"),
        (True, {"low": 0, "high": 1, "integer": True}, r"n must be an integer in \[0, 1\], got True"),
        (0.0, {"low": 0.0, "high": 1.0, "low_open": True}, r"n must be a number in \(0, 1\], got 0.0"),
        (math.nan, {}, r"n must be a number in \[-inf, inf\], got nan"),
        (math.inf, {"low": 0.0}, r"n must be a number in \[0, inf\], got inf"),
        ("3", {}, r"n must be a number in \[-inf, inf\], got '3'"),
    ],
)
def test_check_range_names_the_argument_and_its_interval(value, kwargs, message):
    with pytest.raises(ValueError, match=message):
        check_range("n", value, **kwargs)


def test_check_bool_rejects_integers():
    with pytest.raises(ValueError, match="flag must be True or False, got 1"):
        check_bool("flag", 1)


def test_hyperparameters_follow_the_same_rule():
    entry = load_entry(
        "ddqn", "RanchPatrol-v0", overrides={"batch_size": np.int64(64), "learning_rate": np.float32(0.5)}
    )
    assert entry.model_kwargs["batch_size"] == 64 and type(entry.model_kwargs["batch_size"]) is int
    assert type(entry.model_kwargs["learning_rate"]) is float
    with pytest.raises(HyperparamError, match="batch_size must be int"):
        load_entry("ddqn", "RanchPatrol-v0", overrides={"batch_size": np.bool_(True)})
    with pytest.raises(HyperparamError, match=r"learning_rate must be float in \(0, inf\], got inf"):
        load_entry("ddqn", "RanchPatrol-v0", overrides={"learning_rate": math.inf})  # finite, as check_range


def test_env_kwarg_ranges_are_the_envs_own():
    # the env allows 1-200 animals; the loader holds no copy of that range but reports the env's check
    with pytest.raises(
        HyperparamError, match=r"env_kwargs: n_cattle must be an integer in \[1, 200\], got 201"
    ):
        load_entry("ddqn", "RanchHerding-v0", overrides={"env_kwargs": {"n_cattle": 201}})
    assert (
        load_entry("ddqn", "RanchHerding-v0", overrides={"env_kwargs": {"n_cattle": 200}}).env_kwargs[
            "n_cattle"
        ]
        == 200
    )
