"""One-line errors for ``sb3-ranch zoo``: bad options end with ``sb3-ranch zoo CMD: error: ...`` on
stderr and exit status 2, like the ``sb3-ranch`` CLI, instead of rl_zoo3's full usage text or a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from typing import NoReturn


class ZooUsageError(Exception):
    """A bad command line option of ``sb3-ranch zoo`` (wrong algorithm, missing folder, bad storage URL);
    :func:`sb3_ranch.zoo.cli.main` prints it as one line and returns 2."""


def first_line(error: BaseException) -> str:
    """The first non-empty line of ``str(error)`` (sqlalchemy appends background links on later lines).

    :param error: any exception
    """
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


def _raise_usage_error(self: argparse.ArgumentParser, message: str) -> NoReturn:
    raise ZooUsageError(message)


@contextlib.contextmanager
def parser_errors_raise() -> Iterator[None]:
    """For the call, ``argparse`` errors raise :class:`ZooUsageError` instead of printing the whole usage
    and exiting (rl_zoo3 builds its parsers inside ``train()``/``enjoy()``, so the class is patched)."""
    saved = argparse.ArgumentParser.error
    argparse.ArgumentParser.error = _raise_usage_error  # type: ignore[method-assign]
    try:
        yield
    finally:
        argparse.ArgumentParser.error = saved  # type: ignore[method-assign]
