"""`mms-player check`: the plan as a table or JSON, errors with row and column, exit 0 / 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mms_lexicon import EXAMPLES, example_lexicon

from mms_player.cli import check as check_cli
from mms_player.cli import main


@pytest.fixture
def lexicon(monkeypatch):
    """The examples' table lexicon instead of a dictionary folder (keeps the test independent of assets)."""
    seen = []

    def fake(path):
        seen.append(path)
        return example_lexicon(), None

    monkeypatch.setattr(check_cli, "_lexicon", fake)
    return seen


def write(tmp_path: Path, text: str) -> str:
    path = tmp_path / "t.mms.csv"
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_valid_file_prints_the_plan_and_exits_0(lexicon, capsys) -> None:
    code = main(["check", str(EXAMPLES / "compounds-and-arms.mms.csv"), "--dictionary", "DIR"])
    out = capsys.readouterr().out
    assert code == 0 and lexicon == [["DIR"]]  # --dictionary repeats (stacked), so a list
    lines = out.splitlines()
    assert lines[0].split() == ["row", "line", "gloss", "class", "start", "end", "speed", "inflections"]
    assert any(line.split()[:4] == ["2", "3", "num:1-5-9-7", "num"] for line in lines)
    assert any(line.split()[:3] == ["2", "3", "num:9"] for line in lines)  # a compound part
    assert "<HOLD> [domarm=INDEX]" in out and lines[-1].startswith("OK: 9 rows")


def test_inflections_used_are_listed(lexicon, capsys) -> None:
    assert main(["check", str(EXAMPLES / "all-columns.mms.csv")]) == 0
    row3 = [line for line in capsys.readouterr().out.splitlines() if line.startswith("3 ")][0]
    assert row3.split()[-1] == "domhandreloc,domhandrot"


def test_invalid_file_prints_errors_with_row_and_column_and_exits_2(lexicon, tmp_path, capsys) -> None:
    path = write(tmp_path, "maingloss,duration\nINDEX,0.5\nINDX,abc\n")
    assert main(["check", path]) == 2
    out = capsys.readouterr().out
    assert "error: line 3, row 2, column duration ['abc']" in out
    assert "error: line 3, row 2, column maingloss ['INDX']" in out and "did you mean INDEX" in out
    assert out.splitlines()[-1].startswith("INVALID")


def test_json_output_has_the_contract_shape(lexicon, tmp_path, capsys) -> None:
    path = write(tmp_path, "maingloss,duration,transition,headrotx,headroty,headrotz\n"
                           "num:1-5,2,0.5,0,0.3,0\n<HOLD>,0.5,0,,,\n")
    assert main(["check", path, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {"rows", "duration", "errors", "warnings"} and data["duration"] == 3.0
    assert [(r["row"], r["gloss"], r["part_of"]) for r in data["rows"]] == [
        (1, "num:1-5", None), (1, "num:1", 1), (1, "num:5", 1), (2, "<HOLD>", None)]
    first = data["rows"][0]
    assert (first["class"], first["start"], first["end"], first["hold"], first["inflections"]) == (
        "num", 0.5, 2.5, False, ["headrot"])
    assert data["rows"][3]["hold"] is True


def test_json_errors(lexicon, tmp_path, capsys) -> None:
    assert main(["check", write(tmp_path, "maingloss\n<HOLD>\n"), "--json"]) == 2
    data = json.loads(capsys.readouterr().out)
    assert data["rows"] == [] and data["errors"][0]["code"] == "hold-first"
    err = data["errors"][0]
    assert (err["row"], err["line"], err["column"]) == (1, 2, "maingloss")


def test_options_reach_the_planner(lexicon, tmp_path, capsys) -> None:
    path = write(tmp_path, "maingloss,framestart,frameend,duration,transition,headrotx,headroty,headrotz\n"
                           "INDEX,0,0.5,0.2,0,0.1,,\n")
    assert main(["check", path, "--absolute", "--without-inflection", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["mode"], data["rows"][0]["end"], data["rows"][0]["inflections"]) == ("absolute", 0.5, [])
    flags = ["--relative", "--ignore-gloss-duration", "--without-inflection", "--json"]
    assert main(["check", path, *flags]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["mode"], data["rows"][0]["end"]) == ("relative", 0.8)


def test_missing_file_and_bad_dictionary_are_errors_not_traces(tmp_path, capsys) -> None:
    assert main(["check", str(tmp_path / "missing.mms.csv"), "--dictionary", str(tmp_path)]) == 2
    assert "error" in capsys.readouterr().out
    assert main(["check", str(EXAMPLES / "minimal.mms.csv"), "--dictionary", str(tmp_path / "nope")]) == 2
    assert "dictionary" in capsys.readouterr().out


def test_with_the_reference_dictionary(shared_dir: Path, capsys) -> None:
    folder = shared_dir / "reference" / "upstream" / "dictionary"
    example = shared_dir / "mms-examples" / "Hold-INDEX-X6.mms.csv"
    assert main(["check", str(example), "--dictionary", str(folder), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["rows"]) == 8 and data["rows"][1]["hold"] and data["duration"] == pytest.approx(3.2)


def test_default_dictionary_is_the_demo(capsys) -> None:
    assert main(["check", str(EXAMPLES / "relative-timing.mms.csv")]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("OK: 9 rows")


def test_fingerspell_unknown_flag(lexicon, tmp_path, capsys) -> None:
    path = write(tmp_path, "maingloss\nABBA\n")
    assert main(["check", path]) == 2
    capsys.readouterr()
    assert main(["check", path, "--fingerspell-unknown"]) == 0
    out = capsys.readouterr().out
    assert "fingerspelled (fa:A fa:B fa:B fa:A)" in out and out.splitlines()[-1].startswith("OK: 1 rows")


def test_a_folder_is_an_error_not_text(tmp_path, capsys) -> None:
    """The FILE argument is always a path: a folder named like text must not be read as an MMS."""
    from mms_player.cli import main

    code = main(["check", str(tmp_path)])
    assert code == 2
    assert "is a folder" in capsys.readouterr().out
