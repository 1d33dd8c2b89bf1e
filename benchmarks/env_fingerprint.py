"""Reproducibility check of the env code: SHA-256 fingerprints of seeded episodes vs the recorded ones.

Usage::

    python benchmarks/env_fingerprint.py            # compare with benchmarks/env_fingerprint.json
    python benchmarks/env_fingerprint.py --write    # record this platform's fingerprints (a declared change)

Every setting of ``sb3_ranch.envs.fingerprint.SETTINGS`` (paper-literal discrete and continuous, tuned
shaped, large herd), every task, random and heuristic actions, three seeded episodes each, plus the vector
path (``make_vec_env``, 2 copies, 400 vector steps). Exit status 1 if any fingerprint differs.

The bits depend on the platform (``numerics_platform``: the versions of numpy, pymunk and numba, and numpy's
SIMD level, since numpy's ``exp`` / ``log`` / ``cos`` / ``tanh`` / ``arctan2`` loops differ in the last bits
between AVX2 and AVX-512 machines), so the file keeps one record per platform. The script compares with
the record of this platform; with none it says so, compares with the nearest record (the same SIMD level,
else the first) and exits with 2. ``--write`` replaces this platform's record (or adds one) and keeps the
others.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from sb3_ranch.envs.fingerprint import SETTINGS, episode_fingerprints, numerics_platform, vector_fingerprint

RECORD = Path(__file__).with_name("env_fingerprint.json")


def load_records(path: Path | None = None) -> list[dict[str, Any]]:
    """The records of ``path`` (default :data:`RECORD`): ``[{"platform": {...}, "commit": str,
    "fingerprints": {setting: {key: digest}}}, ...]``."""
    return json.loads((path or RECORD).read_text())["records"]


def platform_record(records: list[dict[str, Any]], platform: dict[str, str]) -> dict[str, Any] | None:
    """The record made on ``platform``, if any."""
    return next((record for record in records if record["platform"] == platform), None)


def _commit() -> str:
    """The checkout's commit (with ``+changes`` if the tree differs from it), for the record."""
    root = Path(__file__).parents[1]
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True)
    return (head.stdout.strip() or "unknown") + ("+changes" if dirty.stdout.strip() else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--write", action="store_true", help=f"record this platform's fingerprints in {RECORD.name}"
    )
    args = parser.parse_args()
    current = {
        setting: {**episode_fingerprints(setting), **vector_fingerprint(setting)} for setting in SETTINGS
    }
    platform, records = numerics_platform(), load_records()
    if args.write:
        record = {"platform": platform, "commit": _commit(), "fingerprints": current}
        others = [r for r in records if r["platform"] != platform]
        RECORD.write_text(json.dumps({"records": [*others, record]}, indent=2) + "\n")
        print(f"wrote {RECORD} (the record of {platform}; {len(others)} other record(s) kept)")
        return
    record = platform_record(records, platform)
    if record is None:
        nearest = [r for r in records if r["platform"]["simd"] == platform["simd"]] or records
        record = nearest[0]
        print(f"note: no record for {platform}; comparing with the one of {record['platform']}")
    mismatches = 0
    for setting, digests in current.items():
        for key, digest in digests.items():
            same = record["fingerprints"].get(setting, {}).get(key) == digest
            mismatches += not same
            print(f"{setting:17s} {key:24s} {digest[:16]}  {'same' if same else 'DIFFERENT'}")
    print("bit-identical to the record" if not mismatches else f"{mismatches} fingerprints DIFFER")
    own = record["platform"] == platform
    sys.exit(0 if own and not mismatches else 1 if own else 2)


if __name__ == "__main__":
    main()
