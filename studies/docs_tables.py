"""Every generated table in the docs against the committed records, in one command.

    python studies/docs_tables.py             # exit 1 if a table differs from what its record gives
    python studies/docs_tables.py --write     # rewrite every block from its record

Two kinds of blocks. ``<!-- table:<record>/<table> -->`` shows a table of a ``sb3-ranch compare`` record
(``results_record/<record>.json``), rebuilt by ``sb3-ranch tables``. ``<!-- NAME -->`` shows the table of a
study or benchmark script, rebuilt by that script's own table function from its record under
``results_record/`` (:data:`BLOCKS`: page, block name, record, script). Nothing is trained or played: the
records hold what the tables need. The tests check each block on its own (``tests/``); this is the same
check over all pages at once, and the way to rewrite them after a new record.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "studies"), str(ROOT / "benchmarks")]
RECORDS = ROOT / "results_record"
#: the pages whose ``table:`` blocks ``sb3-ranch tables`` rebuilds
PAGES = ["README.md", "docs/*.md", "docs/tuning/*.md", "results_record/README.md"]


def _json(path: Path) -> object:
    return json.loads(path.read_text(encoding="utf-8"))


# the builders: each returns its block's table from the committed record(s), as its script prints it
def _ladder() -> str:
    import coordination_ladder as ladder

    from sb3_ranch.experiments.results import read_summary

    scores, levels = ladder.scores_from_json(RECORDS / "studies" / "ladder.json")
    summaries = sorted(ladder.RECORDED_SUMMARIES.glob(ladder.RECORDED_PATTERN))
    records = [record for path in summaries for record in read_summary(path)["records"]]
    return ladder.tables(scores, levels, ladder.match_summaries(scores, records))


def _settings(folder: str, pattern: str) -> Callable[[], str]:
    def build() -> str:
        import ctde_tuning

        return ctde_tuning.text(sorted((RECORDS / folder).glob(pattern)))

    return build


def _heuristic(name: str) -> Callable[[], str]:
    def build() -> str:
        import heuristic_success

        return heuristic_success.table(_json(RECORDS / "heuristic_success" / f"{name}.json"))

    return build


def _suite(record: str) -> Callable[[], str]:
    def build() -> str:
        import _suite_tables
        import standard_suite

        recorded = standard_suite.read_record(RECORDS / "studies" / record)
        return _suite_tables.tables_text(recorded, standard_suite.Study.read().reference_row)

    return build


def _anatomy() -> str:
    import interception_anatomy

    return interception_anatomy.table(_json(RECORDS / "studies" / "interception_anatomy.json"))


def _clone_probe() -> str:
    import clone_probe

    return clone_probe.table(_json(RECORDS / "studies" / "clone_probe.json"))


def _floor() -> str:
    import bench_floor

    return bench_floor.table(_json(RECORDS / "benchmarks" / "floor.json"))


def _tau_trace() -> str:
    import tau_trace

    return tau_trace.table(_json(RECORDS / "studies" / "tau_trace.json"))


def _learning() -> str:
    import bench_learning

    return bench_learning.table(_json(RECORDS / "benchmarks" / "learning.json"))


def _standard() -> str:
    import standard_record

    return standard_record.tables()


def _buffer_stats(name: str) -> Callable[[], str]:
    def build() -> str:
        import buffer_stats

        return buffer_stats.table(_json(RECORDS / "studies" / f"{name}.json"))

    return build


def _simple_spread() -> str:
    import simple_spread

    return simple_spread.table(RECORDS / "studies" / "simple_spread")


#: (page, block name, how to build it from its record)
BLOCKS: list[tuple[str, str, Callable[[], str]]] = [
    ("docs/environments.md", "ladder-tables", _ladder),
    *(
        ("docs/environments.md", f"heuristic-success:{path.stem}", _heuristic(path.stem))
        for path in sorted((RECORDS / "heuristic_success").glob("*.json"))
    ),
    ("docs/tuning/ctde.md", "ctde-tuning-results", _settings("ctde_tuning", "T*.json")),
    ("docs/tuning/coordination.md", "interception-levers", _settings("interception_levers", "*.json")),
    ("docs/tuning/coordination.md", "interception-anatomy", _anatomy),
    ("docs/tuning/coordination.md", "clone-probe", _clone_probe),
    ("docs/experiments.md", "standard-tables", _standard),
    ("docs/experiments.md", "ablations-buffer", _buffer_stats("ablations_buffer")),
    ("docs/replay_buffer.md", "suite-tables", _suite("suite_report.json")),
    ("docs/replay_buffer.md", "suite-tuning-tables", _suite("suite_tuning.json")),
    ("docs/algorithm.md", "simple-spread", _simple_spread),
    ("docs/benchmarks.md", "bench-floor", _floor),
    ("docs/algorithm.md", "tau-trace", _tau_trace),
    ("docs/algorithm.md", "bench-learning", _learning),
]


def rebuild(page_text: str, name: str, table: str) -> str:
    """``page_text`` with block ``name`` holding ``table``; ``ValueError`` if the page lacks the block."""
    pattern = re.compile(rf"(<!-- {re.escape(name)} -->\n).*?(\n<!-- /{re.escape(name)} -->)", re.S)
    if not pattern.search(page_text):
        raise ValueError(f"the page lacks the <!-- {name} --> block")
    return pattern.sub(lambda match: match.group(1) + table + match.group(2), page_text, count=1)


def page_paths() -> list[Path]:
    """The pages that hold generated tables (:data:`PAGES`)."""
    return [path for pattern in PAGES for path in sorted(ROOT.glob(pattern))]


def unlisted_blocks() -> list[str]:
    """Study blocks found in the pages but missing from :data:`BLOCKS` (each would go unchecked)."""
    listed = {(page, name) for page, name, _ in BLOCKS}
    found = []
    for path in page_paths():
        text, page = path.read_text(encoding="utf-8"), str(path.relative_to(ROOT))
        for name in re.findall(r"<!-- ([a-z][\w:-]*) -->\n", text):
            if not name.startswith("table:") and f"<!-- /{name} -->" in text and (page, name) not in listed:
                found.append(f"{page}: {name}")
    return found


def study_blocks(
    write: bool, blocks: list[tuple[str, str, Callable[[], str]]] = BLOCKS, root: Path = ROOT
) -> list[str]:
    """Check (or rewrite) every study block; returns the stale ones as ``page: name``."""
    stale = []
    for page, name, build in blocks:
        path = root / page
        text = path.read_text(encoding="utf-8")
        rewritten = rebuild(text, name, build())
        state = "up to date"
        if rewritten != text:
            stale.append(f"{page}: {name}")
            state = "rewritten" if write else "stale"
            if write:
                path.write_text(rewritten, encoding="utf-8")
        print(f"{page}: <!-- {name} -->, {state}")
    return stale


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--write", action="store_true", help="rewrite the blocks instead of checking them")
    args = parser.parse_args()
    from sb3_ranch.experiments.cli import main as sb3_ranch

    unlisted = unlisted_blocks()
    if unlisted:
        parser.error(f"blocks without a builder in BLOCKS: {unlisted}")
    code = sb3_ranch(["tables", "--write" if args.write else "--check", *map(str, page_paths())])
    stale = study_blocks(args.write)
    return code if args.write else int(code != 0 or bool(stale))


if __name__ == "__main__":
    sys.exit(main())
