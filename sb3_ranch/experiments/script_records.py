"""The JSON records of the study and benchmark scripts, read and written one way: ``--json`` writes one,
``--from-json`` prints its table without running anything.

A record is one JSON object; its reader names the keys a record of that script has, so a wrong or missing
file is a clear argparse error, not a traceback from the table code.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any


def add_record_options(parser: argparse.ArgumentParser, nothing_run: str = "run nothing") -> None:
    """``--json PATH`` (also write the record) and ``--from-json PATH`` (print its table, ``nothing_run``)."""
    parser.add_argument("--json", type=Path, help="also write the record here")
    parser.add_argument("--from-json", type=Path, help=f"print the table of a --json record; {nothing_run}")


def read_record(parser: argparse.ArgumentParser, args: argparse.Namespace, keys: set[str]) -> dict[str, Any]:
    """The record of ``--from-json``; ``parser.error`` if ``--json`` is given too, or if the file is missing,
    not JSON or lacks one of ``keys``."""
    if args.json is not None:
        parser.error("--from-json prints a record; it takes no --json")
    path: Path = args.from_json
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        record = None
    if not isinstance(record, dict) or not keys <= set(record):
        parser.error(f"--from-json: {path} is missing or not a record of this script (keys {sorted(keys)})")
    return record


def write_record(record: dict[str, Any], path: Path) -> None:
    """``record`` as indented JSON at ``path`` (parent folders made)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
