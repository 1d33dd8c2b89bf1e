"""Argument checks raising ``ValueError`` that name the argument and its allowed range."""

from __future__ import annotations

from typing import Any

import numpy as np


def check_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    integer: bool = False,
) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a real (or integer) number in the interval.

    :param name: argument name used in the message.
    :param value: the value to check.
    :param low: lower bound (``-inf`` for none).
    :param high: upper bound (``inf`` for none).
    :param low_open: exclude ``low``.
    :param high_open: exclude ``high``.
    :param integer: require an integer.
    """
    kinds = (int, np.integer) if integer else (int, float, np.integer, np.floating)
    interval = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, kinds) or not np.isfinite(value):
        raise ValueError(f"{name} must be {kind} in {interval}, got {value!r}")
    too_low = value <= low if low_open else value < low
    too_high = value >= high if high_open else value > high
    if too_low or too_high:
        raise ValueError(f"{name} must be {kind} in {interval}, got {value!r}")


def check_bool(name: str, value: Any) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
