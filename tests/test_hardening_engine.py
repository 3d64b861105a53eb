"""Regression tests of the engine's hardening (issue: no crash, no amplification, no unbounded work).

Each test replays one input the fuzz campaign found and holds the engine to a clear error (row,
column, limit) instead of a trace, an unbounded list of findings or an allocation of gigabytes.
"""

from __future__ import annotations

import difflib
import tracemalloc

import pytest

from converter.dictionary import load_dictionary
from converter.limits import LimitExceeded
from converter.mms import read_mms
from converter.mms.collect import MAX_DIAGNOSTICS
from converter.mms.columns import MIN_ROW_SECONDS
from converter.mms.size import MAX_CELLS, MAX_CELLS_PER_ROW, MAX_ROWS, check_size, line_count
from converter.pipeline import check
from converter.realize import RealizeOptions, check_output_size, output_frames, realize
from converter.realize.report import capped, combined
from converter.realize.report import warning as realize_warning
from mms_player.cli import main


@pytest.fixture(scope="module")
def dictionary():
    return load_dictionary(None)


def _codes(diagnostics) -> list[str]:
    return [d.code for d in diagnostics]


# -- 1. tiny positive durations --------------------------------------------------------------------

@pytest.mark.parametrize("text, column", [
    ("maingloss,duration\nINDEX,1e-17\n", "duration"),
    ("maingloss,duration\nnum:1-5-3-9-2,5e-324\n", "duration"),
    ("maingloss,duration\nINDEX,0.5\nINDEX,0.0009\n", "duration"),
    ("maingloss,framestart,frameend\nINDEX,1,1.0000001\n", "frameend"),
    ("maingloss,framestart,frameend\nINDEX,86000,86000.0000000001\n", "frameend"),
])
def test_a_row_shorter_than_the_minimum_is_an_error_naming_row_and_column(dictionary, text, column) -> None:
    result = check(text.encode(), dictionary)
    assert result.plan is None
    short = [d for d in result.errors if d.code == "too-short"]
    assert len(short) == 1 and short[0].column == column and short[0].row == text.count("\n") - 1
    assert f"{MIN_ROW_SECONDS:g} s" in short[0].message


def test_a_row_of_exactly_the_minimum_plans_and_realises(dictionary) -> None:
    result = check(f"maingloss,duration\nINDEX,{MIN_ROW_SECONDS}\nnum:1-5-3-9-2,{MIN_ROW_SECONDS}\n".encode(),
                   dictionary)
    assert result.ok, result.errors
    assert realize(result.plan, dictionary, RealizeOptions(fps=240)).motion.frames > 0


def test_cli_check_on_a_tiny_duration_exits_2_without_a_trace(tmp_path, capsys) -> None:
    path = tmp_path / "z.csv"
    path.write_text("maingloss,duration\nINDEX,1e-17\n")
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr()
    assert "line 2, row 1, column duration" in out.out and "Traceback" not in out.out + out.err


# -- 2. rows counted as the reader counts them; findings capped everywhere ----------------------------

def test_line_count_counts_cr_crlf_and_lf_line_ends_alike() -> None:
    assert line_count(b"a\rb\rc") == line_count(b"a\nb\nc") == line_count(b"a\r\nb\r\nc") == 3
    assert line_count("a\r\n\rb") == 3  # CRLF is one end, the lone CR another


def test_check_size_refuses_cr_only_rows_beyond_the_limit() -> None:
    data = b"maingloss\r" + b"A\r" * 5000
    with pytest.raises(LimitExceeded) as exc:
        check_size(data, max_rows=2000)
    assert (exc.value.name, exc.value.limit, exc.value.actual) == ("rows", 2000, 5001)
    assert "2000" in exc.value.message and exc.value.hint


def test_the_reader_refuses_more_lines_than_its_row_limit_before_parsing() -> None:
    table = read_mms(b"maingloss\r" + b"A\r" * MAX_ROWS + b"A")
    assert table.rows == () and _codes(table.diagnostics) == ["too-many-rows"]
    assert table.diagnostics[0].value == str(MAX_ROWS + 1)


def test_unknown_gloss_errors_are_capped_with_a_summary_of_the_rest(dictionary) -> None:
    rows = 5000
    result = check(b"maingloss\r" + b"A\r" * rows, dictionary)
    assert len(result.errors) == MAX_DIAGNOSTICS + 1
    summary = result.errors[-1]
    assert summary.code == "too-many-problems" and summary.value == str(rows - MAX_DIAGNOSTICS)
    assert all(d.code == "unknown-gloss" for d in result.errors[:-1])


def test_reader_and_planner_findings_share_one_cap(dictionary) -> None:
    # 150 bad numbers (reader) and 150 unknown glosses (planner): 200 kept, one summary of 100.
    text = "maingloss,duration\n" + "INDEX,abc\n" * 150 + "NOPE,0.5\n" * 150
    result = check(text.encode(), dictionary)
    kept = result.errors + result.warnings
    assert len(kept) == MAX_DIAGNOSTICS + 1
    assert sum(int(d.value) for d in kept if d.code == "too-many-problems") == 100


def test_the_did_you_mean_search_runs_only_for_findings_that_are_kept(dictionary, monkeypatch) -> None:
    calls = []
    real = difflib.get_close_matches

    def counting(*args, **kwargs):
        calls.append(args[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(difflib, "get_close_matches", counting)  # a spy: the real function still runs
    calls.clear()
    header = ",".join(["maingloss"] + [f"col{j}" for j in range(900)])
    table = read_mms(header + "\nINDEX\n")
    assert len(calls) <= MAX_DIAGNOSTICS
    assert table.diagnostics[-1].code == "too-many-problems"


def test_realisation_warnings_are_capped() -> None:
    warnings = [realize_warning("clamped", r, f"row {r} clamped", "domhandrot") for r in range(1, 500)]
    out = capped(warnings)
    assert len(out) == MAX_DIAGNOSTICS + 1
    assert out[-1]["code"] == "too-many-problems" and out[-1]["value"] == str(499 - MAX_DIAGNOSTICS)
    assert capped(warnings[:10]) == warnings[:10]


def test_plan_and_realisation_warnings_share_one_cap_and_one_summary() -> None:
    plan = capped([realize_warning("unknown-column", None, f"column c{i} unused") for i in range(450)])
    realised = capped([realize_warning("clamped", r, f"row {r}", "domhandrot") for r in range(1, 300)])
    out = combined(plan, realised)  # what a server answer carries
    assert len(out) == MAX_DIAGNOSTICS + 1
    assert [w["code"] for w in out].count("too-many-problems") == 1
    assert out[-1]["value"] == str(450 + 299 - MAX_DIAGNOSTICS)
    assert out[:MAX_DIAGNOSTICS] == plan[:MAX_DIAGNOSTICS]  # the first ones, in order
    assert combined(plan[:3], realised[:4]) == plan[:3] + realised[:4]


# -- 3. and 5. pathological shapes refused before the table is built ----------------------------------

def test_a_line_with_900000_separators_is_refused_naming_the_line() -> None:
    text = "maingloss,duration\nINDEX,0.5\nINDEX,0.5" + "," * 900_000 + "\n"
    tracemalloc.start()
    table = read_mms(text)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert _codes(table.diagnostics) == ["too-many-cells-per-row"]
    d = table.diagnostics[0]
    assert d.line == 3 and d.value == "900002" and str(MAX_CELLS_PER_ROW) in d.message
    assert peak < 50 * len(text)  # no table of 900,000 cells was built
    with pytest.raises(LimitExceeded) as exc:
        check_size(text.encode())
    assert exc.value.name == "cells-per-row" and exc.value.actual == 900_002


def test_separators_inside_quotes_are_not_cells() -> None:
    text = 'maingloss,duration\n"' + "," * 5000 + '",0.5\n'
    assert check_size(text).widest == 2
    assert "too-many-cells-per-row" not in _codes(read_mms(text).diagnostics)


def test_a_quoted_cell_spanning_lines_is_one_cell() -> None:
    text = 'maingloss,duration\n"a' + "\n,,,," * (MAX_CELLS // 4) + '",0.5\n'  # per line: few separators
    shape = check_size(text)
    assert shape.widest == 2 and shape.cells == 2 * shape.lines


def test_a_quoted_record_too_wide_is_refused() -> None:
    text = 'maingloss,duration\n"a",' + "," * 2000 + "\n"
    assert _codes(read_mms(text).diagnostics) == ["too-many-cells-per-row"]


def test_a_10_5_column_header_is_refused_on_line_1_below_the_blank_lines() -> None:
    text = "\n\n" + ",".join(f"col{j}" for j in range(100_000)) + "\nINDEX\n"
    table = read_mms(text)
    assert _codes(table.diagnostics) == ["too-many-cells-per-row"] and table.diagnostics[0].line == 3


def test_rows_times_widest_row_beyond_the_grid_limit_is_refused() -> None:
    width = MAX_CELLS_PER_ROW - 1
    lines = MAX_CELLS // width + 2
    text = "maingloss" + "," * (width - 1) + "\n" + "INDEX\n" * (lines - 1)
    table = read_mms(text)
    assert _codes(table.diagnostics) == ["too-many-cells"]
    with pytest.raises(LimitExceeded) as exc:
        check_size(text)
    assert exc.value.name == "cells" and exc.value.actual > MAX_CELLS


# -- 4. and 6. output size checked from the plan, before allocating -----------------------------------

def test_output_frames_is_what_realize_makes(dictionary) -> None:
    for text, fps in [("maingloss,duration\nINDEX,0.5\nINDEX,0.3\n", 60.0),
                      ("maingloss,framestart,frameend\nINDEX,0,1\nINDEX,3,3.5\n", 24.0),
                      ("maingloss,duration\nnum:1-5-3-9-2,0.001\nINDEX,0.001\n", 240.0)]:
        plan = check(text.encode(), dictionary).plan
        assert output_frames(plan, fps) == realize(plan, dictionary, RealizeOptions(fps=fps)).motion.frames


def test_a_24_hour_plan_is_refused_before_any_frame_is_allocated(dictionary) -> None:
    plan = check(b"maingloss,framestart,frameend\nINDEX,0,1\nINDEX,86000,86001\n", dictionary).plan
    joints = dictionary.skeleton.joint_count
    tracemalloc.start()
    with pytest.raises(LimitExceeded) as exc:
        realize(plan, dictionary, RealizeOptions(fps=60, max_frame_joints=4_000_000))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert exc.value.name == "frames-x-joints" and exc.value.limit == 4_000_000
    assert exc.value.actual == output_frames(plan, 60) * joints > 4_000_000
    assert peak < 5_000_000  # the motion would take gigabytes


def test_the_amplifying_plan_is_refused_for_a_callers_limit(dictionary) -> None:
    plan = check(("maingloss,duration,transition\n" + "INDEX,0.05,59.85\n" * 10).encode(), dictionary).plan
    joints = dictionary.skeleton.joint_count
    frames = output_frames(plan, 120)
    assert check_output_size(plan, 120, joints, frames * joints) == frames  # at the limit: allowed
    with pytest.raises(LimitExceeded) as exc:
        check_output_size(plan, 120, joints, frames * joints - 1)
    assert exc.value.actual == frames * joints and "120 fps" in exc.value.message


def test_cli_realize_refuses_a_24_hour_plan_with_exit_2(tmp_path, capsys) -> None:
    src = tmp_path / "day.mms.csv"
    src.write_text("maingloss,framestart,frameend\nINDEX,0,1\nINDEX,86000,86001\n")
    out = tmp_path / "day.glb"
    assert main(["realize", str(src), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "frames x" in err and "--max-size" in err and "Traceback" not in err and not out.exists()
    short = tmp_path / "short.mms.csv"
    short.write_text("maingloss,duration\nINDEX,0.5\n")
    assert main(["realize", str(short), "-o", str(out), "--max-size", "10"]) == 2
    assert main(["realize", str(short), "-o", str(out), "--max-size", "1000000"]) == 0 and out.exists()


def test_did_you_mean_is_looked_for_a_bounded_number_of_distinct_glosses(dictionary, monkeypatch) -> None:
    from converter.gloss import GlossMatcher
    from converter.timeline import planner

    calls = []
    real = GlossMatcher.closest
    monkeypatch.setattr(GlossMatcher, "closest", lambda self, g, *a: calls.append(g) or real(self, g, *a))
    result = check(("maingloss\n" + "".join(f"QQ{k}\n" for k in range(150))).encode(), dictionary)
    assert len(calls) == planner.MAX_SUGGESTIONS
    hints = [d.hint for d in result.errors if d.code == "unknown-gloss"]
    rest = hints[planner.MAX_SUGGESTIONS:]
    assert len(hints) == 150 and all(h.startswith("check the spelling") for h in rest)


def test_the_gloss_matcher_answers_as_difflib_does(dictionary) -> None:
    """The array pre-filter is difflib's own upper bound: the answers are get_close_matches' answers."""
    from converter.gloss import GlossMatcher, GlossRef

    pool = list(dictionary.glosses())
    by_text = {str(g): g for g in pool}
    matcher = GlossMatcher(pool)
    for text in ("INDX", "num:55", "ABFART", "fa:AB", "hallo", "", "Q", "ABER(1)", "é", "gest:PAUSE",
                 "X" * 300):
        g = GlossRef.parse(text)
        same = difflib.get_close_matches(str(g), [t for t, x in by_text.items() if x.cls == g.cls], n=3,
                                         cutoff=0.5)
        expected = same + [h for h in difflib.get_close_matches(str(g), list(by_text), n=3, cutoff=0.5)
                           if h not in same]
        assert [str(x) for x in matcher.closest(g)] == expected[:3], text
