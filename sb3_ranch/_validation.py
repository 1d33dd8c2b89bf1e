"""Argument checks shared by every subpackage, with one rule for what counts as which kind of value.

- a **bool** is ``bool`` or ``numpy.bool_``;
- an **integer** is ``int`` or a numpy integer (``np.int64`` from an array is fine), never a bool;
- a **number** is an integer, ``float`` or a numpy float, never a bool, and it must be finite.

:func:`check_range` and :func:`check_bool` raise ``ValueError`` naming the argument and its allowed range
(``n_robots must be an integer in [1, 10], got 12``). This module imports nothing of the package, so the
envs, the buffers, the algorithms and the experiment tooling can all use it.
"""

from __future__ import annotations

import math

import numpy as np


def is_bool(value: object) -> bool:
    """True for ``bool`` and ``numpy.bool_``.

    :param value: any value
    """
    return isinstance(value, bool | np.bool_)


def is_integer(value: object) -> bool:
    """True for ``int`` and numpy integers, False for bools.

    :param value: any value
    """
    return isinstance(value, int | np.integer) and not is_bool(value)


def is_number(value: object) -> bool:
    """True for integers (:func:`is_integer`), ``float`` and numpy floats, False for bools (finite or not).

    :param value: any value
    """
    return is_integer(value) or isinstance(value, float | np.floating)


def _bound(value: float) -> str:
    return "inf" if value == math.inf else "-inf" if value == -math.inf else f"{value:g}"


def check_range(
    name: str,
    value: object,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    integer: bool = False,
) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a finite number (or an integer) in the
    interval.

    :param name: argument name used in the message.
    :param value: the value to check.
    :param low: lower bound (``-inf`` for none).
    :param high: upper bound (``inf`` for none).
    :param low_open: exclude ``low``.
    :param high_open: exclude ``high``.
    :param integer: require an integer (:func:`is_integer`).
    """
    ok = is_integer(value) if integer else is_number(value) and math.isfinite(value)  # type: ignore[arg-type]
    if ok:
        too_low = value <= low if low_open else value < low  # type: ignore[operator]
        too_high = value >= high if high_open else value > high  # type: ignore[operator]
        ok = not (too_low or too_high)
    if not ok:  # the message is built only here: the check runs on hot paths (every buffer sample)
        interval = f"{'(' if low_open else '['}{_bound(low)}, {_bound(high)}{')' if high_open else ']'}"
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name} must be {kind} in {interval}, got {value!r}")


def check_bool(name: str, value: object) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a bool (:func:`is_bool`).

    :param name: argument name used in the message.
    :param value: the value to check.
    """
    if not is_bool(value):
        raise ValueError(f"{name} must be True or False, got {value!r}")
