"""The MMS reader: every upstream and project example reads clean; every bad input is a clear value."""

from __future__ import annotations

from pathlib import Path

import pytest
from mms_lexicon import EXAMPLES

from converter.gloss import GlossRef
from converter.mms import read_mms
from converter.mms.columns import ALL_COLUMNS
from converter.mms.nonmanual import NONMANUAL_COLUMNS


def one(table, code: str):
    hits = [d for d in table.diagnostics if d.code == code]
    assert len(hits) == 1, [str(d) for d in table.diagnostics]
    return hits[0]


def test_upstream_examples_read_without_errors(shared_dir: Path) -> None:
    files = sorted((shared_dir / "mms-examples").glob("*.mms.csv"))
    assert len(files) >= 20
    for f in files:
        table = read_mms(f)
        assert table.errors == [], (f.name, [str(d) for d in table.errors])
        assert len(table.rows) > 0
        expected = [d.code for d in table.warnings]
        assert expected in ([], ["maingloss-guessed"]), (f.name, expected)


def test_project_examples_read_clean_and_cover_every_column() -> None:
    files = sorted(EXAMPLES.glob("*.mms.csv"))
    assert len(files) >= 5
    seen: set[str] = set()
    for f in files:
        table = read_mms(f)
        assert table.diagnostics == (), (f.name, [str(d) for d in table.diagnostics])
        seen.update(table.columns)
    assert seen == set(ALL_COLUMNS) | set(NONMANUAL_COLUMNS)  # upstream's 46 and the extension's


def test_first_column_without_a_known_name_is_maingloss(shared_dir: Path) -> None:
    table = read_mms(shared_dir / "mms-examples" / "HandReloc-HandRotIdentity-INDEX-X9.mms.csv")
    d = one(table, "maingloss-guessed")
    assert (d.severity, d.line, d.column, d.value) == ("warning", 1, "maingloss", "q")
    assert table.rows[0].maingloss == "INDEX" and len(table.rows) == 9


def test_german_spreadsheet_export() -> None:
    table = read_mms(EXAMPLES / "german-spreadsheet.mms.csv")
    assert table.delimiter == ";" and table.decimal_comma
    r = table.rows
    assert [x.maingloss for x in r] == ["gest:PAUSENPOSITION", "INDEX", "NICHT", "<HOLD>", "fa:C"]
    assert r[1].transition == 0.4 and r[1].duration == 0.8 and not r[1].duration_pct
    assert r[2].duration == pytest.approx(0.75) and r[2].duration_pct
    assert r[2].inflections["headrot"] == (-0.3, 0.0, 0.1)
    assert r[1].inflections["headrot"] == (0.0, 0.5, 0.0)
    assert "headrot" not in r[0].inflections  # empty group = absent
    assert [x.line for x in r] == [2, 3, 5, 6, 7]  # the blank line 4 is skipped, lines still count
    assert [x.row for x in r] == [1, 2, 3, 4, 5]


def test_bom_crlf_spaces_case_and_aliases() -> None:
    text = "\ufeff MAINGLOSS , Duration ,domgloss, ndomgloss \r\n  INDEX  , 50% , NICHT ,HAUS\r\n\r\n"
    table = read_mms(text)
    assert table.diagnostics == ()
    (row,) = table.rows
    assert (row.maingloss, row.duration, row.duration_pct, row.domarm, row.ndomarm) == (
        "INDEX", 0.5, True, "NICHT", "HAUS")
    assert table.columns == ("maingloss", "duration", "domarm", "ndomarm")


def test_bytes_path_and_text_give_the_same_rows(tmp_path: Path) -> None:
    text = "maingloss,duration,transition\nINDEX,0.5,0.2\nfa:A,100%,0.1\n"
    path = tmp_path / "a.mms.csv"
    path.write_text(text)
    tables = [read_mms(text), read_mms(text.encode()), read_mms(path), read_mms(str(path))]
    assert all(t.rows == tables[0].rows and t.diagnostics == () for t in tables)
    assert tables[0].rows[1].gloss == GlossRef("fa", "A")


def test_windows_1252_and_utf16() -> None:
    table = read_mms("maingloss\nGRÜN\n".encode("cp1252"))
    assert one(table, "encoding").severity == "warning"
    assert table.rows[0].maingloss == "GRÜN"
    assert read_mms("maingloss\nGRÜN\n".encode("utf-16")).rows[0].maingloss == "GRÜN"


def test_any_column_order_and_subset() -> None:
    table = read_mms("headrotz,headroty,headrotx,maingloss\n0.3,0.2,0.1,INDEX\n")
    assert table.rows[0].inflections == {"headrot": (0.1, 0.2, 0.3)}  # values in group order
    assert table.diagnostics == ()


def test_unknown_column_is_a_warning_with_a_suggestion() -> None:
    table = read_mms("maingloss,domhandrelx,colour\nINDEX,1,red\n")
    hits = [d for d in table.diagnostics if d.code == "unknown-column"]
    assert [(d.severity, d.value, d.column) for d in hits] == [("warning", "domhandrelx", "domhandrelx"),
                                                                ("warning", "colour", "colour")]
    assert "domhandrelocx" in hits[0].hint
    assert table.ok and table.rows[0].maingloss == "INDEX"


# (text, code, row, line, column, words in the message)
FAILURES = [
    ("", "empty", None, None, None, "empty"),
    ("duration,transition\n1,2\n", "missing-maingloss", None, 1, "maingloss", "no maingloss"),
    ("maingloss\n", "no-rows", None, 1, None, "no rows"),
    ("maingloss,duration,duration\nINDEX,1,1\n", "duplicate-column", None, 1, "duration", "twice"),
    ("maingloss,transition\nINDEX,0.2\nNICHT,abc\n", "bad-number", 2, 3, "transition", "finite number"),
    ("maingloss,duration\nINDEX,inf\n", "bad-number", 1, 2, "duration", "finite number"),
    ("maingloss,duration\nINDEX,nan\n", "bad-number", 1, 2, "duration", "finite number"),
    ("maingloss,duration\nINDEX,-1\n", "out-of-range", 1, 2, "duration", "outside"),
    ("maingloss,duration\nINDEX,7200\n", "out-of-range", 1, 2, "duration", "outside"),
    ("maingloss,duration\nINDEX,5000%\n", "out-of-range", 1, 2, "duration", "of the recording"),
    ("maingloss,duration\nINDEX,%\n", "bad-number", 1, 2, "duration", "finite number"),
    ("maingloss,transition\nINDEX,-0.5\n", "out-of-range", 1, 2, "transition", "outside"),
    ("maingloss,framestart,frameend\nINDEX,0,99999\n", "out-of-range", 1, 2, "frameend", "outside"),
    ("maingloss,headrotx,headroty,headrotz\nINDEX,45,0,0\n", "out-of-range", 1, 2, "headrotx", "rad"),
    ("maingloss,domhandrelocx,domhandrelocy,domhandrelocz,domhandrelocax,domhandrelocay,domhandrelocaz,"
     "domhandrelocsx,domhandrelocsy,domhandrelocsz\nINDEX,0,0,0,0,0,0,-1,1,1\n",
     "out-of-range", 1, 2, "domhandrelocsx", "factor"),
    ("maingloss,torsorelocx,torsorelocy,torsorelocz,torsorelocax,torsorelocay,torsorelocaz\n"
     "INDEX,500,0,0,0,0,0\n", "out-of-range", 1, 2, "torsorelocx", "cm"),
    ("maingloss,headrotx,headroty,headrotz\nINDEX,0.1,,\nNICHT,0.1,0.2,0.3\n", "partial-group", 1, 2,
     "headroty", "headroty, headrotz are empty"),
    ("maingloss,headrotx,headroty\nINDEX,0.1,0.2\n", "incomplete-group", None, 1, "headrotz",
     "lacks headrotz"),
    ("maingloss\n<HOLD>\nINDEX\n", "hold-first", 1, 2, "maingloss", "cannot be the first row"),
    ("maingloss,domarm\nINDEX,<HOLD>\n", "hold-first", 1, 2, "domarm", "first row"),
    ("maingloss,duration\nINDEX,1\n,2\n", "empty-gloss", 2, 3, "maingloss", "no maingloss"),
]


@pytest.mark.parametrize(("text", "code", "row", "line", "column", "words"), FAILURES,
                         ids=[f[1] + "-" + str(i) for i, f in enumerate(FAILURES)])
def test_failure_modes_name_row_line_column(text, code, row, line, column, words) -> None:
    table = read_mms(text)
    d = one(table, code)
    assert d.severity == "error" and not table.ok
    assert (d.row, d.line, d.column) == (row, line, column)
    assert words in d.message
    assert d.hint
    assert set(d.to_dict()) == {"severity", "code", "row", "line", "column", "value", "message", "hint"}


def test_offending_text_is_reported_as_written() -> None:
    d = one(read_mms("maingloss;transition\nINDEX;0,2x\n"), "bad-number")
    assert d.value == "0,2x" and "0.5" in d.hint


def test_not_text_and_missing_file(tmp_path: Path) -> None:
    assert one(read_mms(b"\x00\x01\x02maingloss"), "not-text").severity == "error"
    d = one(read_mms(tmp_path / "nope.mms.csv"), "file")
    assert "no such file" in d.message and d.value.endswith("nope.mms.csv")
    assert one(read_mms(tmp_path), "file").message.startswith("is a folder")


def test_rows_longer_than_the_header_are_read_with_a_warning() -> None:
    table = read_mms("maingloss,duration\nINDEX,1\nNICHT,1,surprise\n")
    assert table.ok and len(table.rows) == 2
    assert one(table, "extra-cells").row == 2


def test_without_inflection_does_not_validate_inflection_columns() -> None:
    text = "maingloss,headrotx,headroty,headrotz\nINDEX,0.1,,\n"
    assert not read_mms(text).ok
    table = read_mms(text, inflections=False)
    assert table.ok and table.rows[0].inflections == {}


def test_many_bad_cells_are_capped_with_a_summary() -> None:
    text = "maingloss,duration\n" + "INDEX,x\n" * 1000
    table = read_mms(text)
    assert len(table.diagnostics) <= 201
    assert table.diagnostics[-1].code == "too-many-problems" and "800 more" in table.diagnostics[-1].message


def test_blank_lines_above_the_header_and_quoted_newlines_keep_spreadsheet_lines() -> None:
    table = read_mms('\n  \nmaingloss,duration\n"IN\nDEX",1\n\nNICHT,x\n')
    assert [(r.row, r.line) for r in table.rows] == [(1, 4), (2, 6)]
    d = one(table, "bad-number")
    assert (d.row, d.line, d.column) == (2, 6, "duration")


def test_unclosed_quote_is_a_csv_error() -> None:
    d = one(read_mms('maingloss,duration\n"INDEX,1\n'), "csv-syntax")
    assert d.severity == "error" and "quotes" in d.hint
