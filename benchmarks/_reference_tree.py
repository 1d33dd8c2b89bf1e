"""Import another checkout of sb3-ranch next to this one, for A/B timings inside one process.

A speed ratio between two code versions measured in two processes carries the machine's drift between them
(on this project's 2-core box 10-40 % within minutes). Imported under another package name, the reference
runs in the same process as the current code, so the two can be timed in alternated chunks and the drift
cancels. :func:`import_reference` copies ``CHECKOUT/sb3_ranch`` (and ``CHECKOUT/zoo_hparams``, which the
copy's hyperparameter loader finds next to it) into a cache folder as ``sb3_ranch_reference``, rewriting the
package's own imports; files are rewritten only when their text changes, so numba's on-disk cache of the copy
stays valid between invocations.
"""

from __future__ import annotations

import hashlib
import importlib
import re
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

REFERENCE_PACKAGE = "sb3_ranch_reference"
_OWN_NAME = re.compile(r"\bsb3_ranch\b")


def _sync(source: Path, target: Path, rewrite: bool) -> None:
    """Mirror ``source`` into ``target`` (Python files renamed inside when ``rewrite``), touching only the
    files whose contents differ."""
    seen = set()
    for path in source.rglob("*"):
        if "__pycache__" in path.parts or path.is_dir():
            continue
        relative = path.relative_to(source)
        seen.add(relative)
        out = target / relative
        text = path.read_bytes()
        if rewrite and path.suffix == ".py":
            text = _OWN_NAME.sub(REFERENCE_PACKAGE, text.decode()).encode()
        if not out.exists() or out.read_bytes() != text:
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_bytes(text)
    for path in list(target.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.relative_to(target) not in seen:
            path.unlink()


def reference_root(checkout: str | Path) -> Path:
    """The cache folder :func:`import_reference` keeps ``checkout``'s copy in (one per checkout path)."""
    key = hashlib.sha1(str(Path(checkout).resolve()).encode()).hexdigest()[:12]
    return Path(tempfile.gettempdir()) / f"sb3_ranch_reference_{key}"


def import_reference(checkout: str | Path) -> ModuleType:
    """The package of ``checkout`` (a folder holding ``sb3_ranch/``), imported as ``sb3_ranch_reference``.

    :param checkout: another working tree or ``git worktree`` of this repository
    :return: the imported reference package
    """
    checkout = Path(checkout).resolve()
    if not (checkout / "sb3_ranch" / "__init__.py").is_file():
        raise ValueError(f"{checkout} holds no sb3_ranch package (expected {checkout}/sb3_ranch/__init__.py)")
    if REFERENCE_PACKAGE in sys.modules:
        raise RuntimeError(f"{REFERENCE_PACKAGE} is already imported; one reference per process")
    root = reference_root(checkout)
    _sync(checkout / "sb3_ranch", root / REFERENCE_PACKAGE, rewrite=True)
    if (checkout / "zoo_hparams").is_dir():
        _sync(checkout / "zoo_hparams", root / "zoo_hparams", rewrite=False)
    elif (root / "zoo_hparams").exists():
        shutil.rmtree(root / "zoo_hparams")
    sys.path.insert(0, str(root))
    return importlib.import_module(REFERENCE_PACKAGE)
