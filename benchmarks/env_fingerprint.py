"""Reproducibility check of the env code: SHA-256 fingerprints of seeded episodes vs the recorded ones.

Usage::

    python benchmarks/env_fingerprint.py            # compare with benchmarks/env_fingerprint.json
    python benchmarks/env_fingerprint.py --write    # record the current fingerprints (a declared change)

Every setting of ``sb3_ranch.envs.fingerprint.SETTINGS`` (paper-literal discrete and continuous, tuned
shaped), every task, random and heuristic actions, three seeded episodes each, plus the vector path
(``make_vec_env``, 2 copies, 400 vector steps). Exit status 1 if any fingerprint differs. The fingerprints
depend on the versions of numpy, pymunk and numba (recorded next to them): on other versions the script
reports the versions and compares anyway.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numba
import numpy as np
import pymunk

from sb3_ranch.envs.fingerprint import SETTINGS, episode_fingerprints, vector_fingerprint

RECORD = Path(__file__).with_name("env_fingerprint.json")


def versions() -> dict[str, str]:
    """Versions the fingerprints depend on (floating-point results of the physics and the kernels)."""
    return {"numpy": np.__version__, "pymunk": pymunk.version, "numba": numba.__version__}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--write", action="store_true", help=f"write the fingerprints to {RECORD.name}")
    args = parser.parse_args()
    current = {}
    for setting in SETTINGS:
        current[setting] = {**episode_fingerprints(setting), **vector_fingerprint(setting)}
    if args.write:
        RECORD.write_text(json.dumps({"versions": versions(), "fingerprints": current}, indent=2) + "\n")
        print(f"wrote {RECORD}")
        return
    record = json.loads(RECORD.read_text())
    if record["versions"] != versions():
        print(f"note: recorded with {record['versions']}, running {versions()}")
    mismatches = 0
    for setting, digests in current.items():
        for key, digest in digests.items():
            same = record["fingerprints"].get(setting, {}).get(key) == digest
            mismatches += not same
            print(f"{setting:17s} {key:24s} {digest[:16]}  {'same' if same else 'DIFFERENT'}")
    print("bit-identical to the record" if not mismatches else f"{mismatches} fingerprints DIFFER")
    sys.exit(1 if mismatches else 0)


if __name__ == "__main__":
    main()
