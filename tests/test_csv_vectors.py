"""The shared CSV vectors (tests/vectors/csv/*.json): the Python reader splits each text as expected.
web/tests/csv.test.js runs the same files against the editor's web/src/editor/csv.js (node --test)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from converter.mms import read_mms
from converter.mms.csvtext import detect_delimiter, normalise, split_cells

VECTORS = sorted((Path(__file__).parent / "vectors" / "csv").glob("*.json"))


def _load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def test_there_are_vectors() -> None:
    assert len(VECTORS) >= 15


@pytest.mark.parametrize("path", VECTORS, ids=[p.stem for p in VECTORS])
def test_vector(path: Path) -> None:
    v = _load(path)
    grid = split_cells(normalise(v["text"]))
    assert grid is not None
    assert grid.delimiter == v["delimiter"] == detect_delimiter(v["text"])
    assert grid.header == v["header"]
    assert grid.rows.tolist() == v["rows"]
    assert (grid.lines, grid.header_line) == (v["lines"], v["header_line"])
    assert read_mms(v["text"]).delimiter == v["delimiter"]


def test_the_reader_addresses_rows_by_the_header_line() -> None:
    """`,,,` above a ; header: the header is found and rows keep their spreadsheet lines."""
    table = read_mms(",,,\nmaingloss;duration\nINDEX;0,5\n")
    assert table.ok and table.delimiter == ";" and table.columns == ("maingloss", "duration")
    assert (table.rows[0].maingloss, table.rows[0].duration, table.rows[0].line) == ("INDEX", 0.5, 3)
