"""The one command over every generated docs table (studies/docs_tables.py): a block is rewritten in place,
a missing block is an error, and every study block of the pages has its builder."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
import docs_tables  # noqa: E402


def test_a_block_is_rewritten_in_place_and_the_rest_kept():
    other = "<!-- other -->\nx\n<!-- /other -->\n"
    page = "intro\n<!-- probe -->\n| old |\n<!-- /probe -->\noutro\n" + other
    rebuilt = docs_tables.rebuild(page, "probe", "| new |\n| rows |")
    assert rebuilt == "intro\n<!-- probe -->\n| new |\n| rows |\n<!-- /probe -->\noutro\n" + other


def test_a_page_without_the_block_is_an_error():
    with pytest.raises(ValueError, match="lacks the <!-- probe --> block"):
        docs_tables.rebuild("no block here\n", "probe", "| t |")


def test_every_study_block_of_the_pages_has_a_builder():
    assert docs_tables.unlisted_blocks() == []
    assert {name for _, name, _ in docs_tables.BLOCKS} >= {"ladder-tables", "suite-tables", "clone-probe"}


def test_a_stale_block_is_reported_in_check_mode_and_rewritten_with_write(tmp_path, capsys):
    page = tmp_path / "page.md"
    page.write_text("a\n<!-- probe -->\n| old |\n<!-- /probe -->\n", encoding="utf-8")
    blocks = [("page.md", "probe", lambda: "| new |")]
    assert docs_tables.study_blocks(False, blocks, tmp_path) == ["page.md: probe"]
    assert "| old |" in page.read_text() and "probe -->, stale" in capsys.readouterr().out
    assert docs_tables.study_blocks(True, blocks, tmp_path) == ["page.md: probe"]
    assert "| new |" in page.read_text() and "rewritten" in capsys.readouterr().out
    assert docs_tables.study_blocks(False, blocks, tmp_path) == []  # now up to date
