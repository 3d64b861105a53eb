"""The planner: where rows play (vs upstream's measured timelines), holds, compounds, arms, options."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from mms_lexicon import EXAMPLES, example_lexicon, reference_lexicon

from converter.gloss import GlossRef
from converter.mms import read_mms
from converter.pipeline import PlanOptions, check
from converter.timeline.planner import PART_FILL, plan_mms

FRAME = 1 / 60
SIMULTANEOUS_EXTRA = {"ZUG": 80, "KOELN": 70, "KOMMEN(-von-hinten)": 90}


def plan_text(text: str, lexicon=None, **opts):
    return check(text, lexicon if lexicon is not None else example_lexicon(), PlanOptions(**opts))


def one(result, code: str):
    hits = [d for d in result.errors + result.warnings if d.code == code]
    assert len(hits) == 1, [str(d) for d in result.errors + result.warnings]
    return hits[0]


def spans(result) -> list[tuple[float, float]]:
    return [(round(r.start, 9), round(r.end, 9)) for r in result.plan.rows]


# -- upstream's measured timelines ------------------------------------------------------------
def _cases(shared: Path) -> list[Path]:
    return sorted((shared / "reference" / "upstream" / "cases").glob("*.timeline.json"))


def test_reference_timelines_match_within_one_frame(shared_dir: Path) -> None:
    lex = reference_lexicon(shared_dir)
    cases = _cases(shared_dir)
    assert len(cases) >= 6
    for case in cases:
        ref = json.loads(case.read_text())
        mode = "relative" if "--use-relative-time" in ref["flags"] else "absolute"
        mms = case.with_name(ref["case"] + ".mms.csv")
        forced = check(mms, lex, PlanOptions(mode=mode))
        inferred = check(mms, lex)
        assert forced.ok and inferred.ok, (case.name, [str(d) for d in forced.errors + inferred.errors])
        assert inferred.mode == mode  # upstream needs a flag; we infer it
        assert spans(inferred) == spans(forced)
        rows = forced.plan.rows
        assert len(rows) == len(ref["rows"])
        for ours, theirs in zip(rows, ref["rows"], strict=True):
            assert ours.hold == (theirs["kind"] == "hold")
            if not ours.hold:
                assert str(ours.gloss) == (theirs["gloss"] if theirs["class"] == "signs"
                                           else f"{theirs['class']}:{theirs['gloss']}")
            for mine, frame in ((ours.start, theirs["start_frame"]), (ours.end, theirs["end_frame"])):
                assert abs(mine - (frame - 1) / 60) <= FRAME + 1e-9, (case.name, theirs["row"], mine, frame)


def test_every_upstream_example_plans_with_a_lexicon_that_has_its_glosses(shared_dir: Path) -> None:
    lex = reference_lexicon(shared_dir, SIMULTANEOUS_EXTRA)
    for f in sorted((shared_dir / "mms-examples").glob("*.mms.csv")):
        result = check(f, lex)
        assert result.ok, (f.name, [str(d) for d in result.errors])
        assert {d.code for d in result.warnings} <= {"too-fast", "maingloss-guessed"}, f.name


def test_project_examples_plan_clean_with_their_lexicon() -> None:
    for f in sorted(EXAMPLES.glob("*.mms.csv")):
        result = check(f, example_lexicon())
        found = [str(d) for d in result.errors + result.warnings]
        assert result.ok and result.warnings == [], (f.name, found)


def test_project_examples_plan_with_the_demo_dictionary() -> None:
    from converter.dictionary import load_dictionary

    demo = load_dictionary(None)
    for f in sorted(EXAMPLES.glob("*.mms.csv")):
        result = check(f, demo)
        assert result.ok, (f.name, [str(d) for d in result.errors])


def test_project_examples_plan_with_the_reference_dictionary(shared_dir: Path) -> None:
    lex = reference_lexicon(shared_dir)
    for f in sorted(EXAMPLES.glob("*.mms.csv")):
        assert check(f, lex).ok, f.name


# -- relative timing --------------------------------------------------------------------------
def test_relative_rows_follow_duration_and_transition() -> None:
    r = plan_text("maingloss,duration,transition\nINDEX,0.5,0.25\nNICHT,50%,0.1\nHAUS,,\n")
    assert r.ok and r.mode == "relative"
    # INDEX 0.25..0.75; NICHT (1 s recorded) 50% = 0.5 s; HAUS empty: 100% (1.2 s) after 0.2 s default
    assert spans(r) == [(0.25, 0.75), (0.85, 1.35), (1.55, 2.75)]
    assert [round(p.speed, 6) for p in r.plan.rows] == [1.6, 2.0, 1.0]
    assert [round(p.transition, 6) for p in r.plan.rows] == [0.25, 0.1, 0.2]
    assert r.plan.duration == pytest.approx(2.75)


def test_holds_freeze_for_their_duration_and_percent_is_of_the_previous_sign() -> None:
    r = plan_text("maingloss,duration,transition\nINDEX,0.5,0\n<HOLD>,0.3,0\n<HOLD>,50%,0\n")
    assert spans(r) == [(0.0, 0.5), (0.5, 0.8), (0.8, 1.2)]  # 50% of INDEX's 0.8 s
    assert [(p.hold, p.gloss, p.speed) for p in r.plan.rows[1:]] == [(True, None, 0.0)] * 2


def test_ignore_gloss_duration_plays_recordings_even_with_percent_rows() -> None:
    # upstream crashes on this combination
    r = plan_text("maingloss,duration,transition\nINDEX,30%,0\nNICHT,0.1,0\n<HOLD>,0.5,0\n",
                  ignore_gloss_duration=True)
    assert r.ok
    assert spans(r) == [(0.0, 0.8), (0.8, 1.8), (1.8, 2.3)]  # holds keep their own duration
    assert [p.speed for p in r.plan.rows[:2]] == [1.0, 1.0]


def test_relative_zero_duration_is_an_error() -> None:
    r = plan_text("maingloss,duration\nINDEX,0.5\nNICHT,0\n", mode="relative")
    d = one(r, "zero-duration")
    assert (d.row, d.line, d.column) == (2, 3, "duration") and r.plan is None


# -- absolute timing --------------------------------------------------------------------------
def test_absolute_mode_is_inferred_and_rows_keep_their_times() -> None:
    r = plan_text("maingloss,framestart,frameend,duration,transition\nINDEX,0,0.5,0,0\nNICHT,0.8,1.9,0,0\n")
    assert r.mode == "absolute" and spans(r) == [(0.0, 0.5), (0.8, 1.9)]
    assert r.plan.rows[1].speed == pytest.approx(1.0 / 1.1)
    assert r.plan.rows[1].transition == pytest.approx(0.3)


def test_absolute_framestart_equal_frameend_is_a_clear_error() -> None:
    # upstream crashes on this
    r = plan_text("maingloss,framestart,frameend\nINDEX,0,0.5\nNICHT,1,1\n", mode="absolute")
    d = one(r, "zero-length")
    assert (d.row, d.line, d.column) == (2, 3, "frameend") and "equals framestart" in d.message


def test_absolute_end_before_start_overlap_and_missing() -> None:
    d = one(plan_text("maingloss,framestart,frameend\nINDEX,1,0.5\n"), "end-before-start")
    assert (d.row, d.column) == (1, "frameend")
    d = one(plan_text("maingloss,framestart,frameend\nINDEX,0,1\nNICHT,0.5,2\n"), "overlap")
    assert (d.row, d.line, d.column) == (2, 3, "framestart") and "before row 1 ends" in d.message
    d = one(plan_text("maingloss,framestart,frameend\nINDEX,0,1\nNICHT,,2\n"), "missing-time")
    assert (d.row, d.column) == (2, "framestart")


def test_absolute_rows_play_in_time_order_with_a_warning() -> None:
    r = plan_text("maingloss,framestart,frameend\nNICHT,2,3\nINDEX,0,1\n")
    assert r.ok and [p.row for p in r.plan.rows] == [2, 1]
    assert one(r, "order").row == 2
    d = one(plan_text("maingloss,framestart,frameend\nINDEX,2,3\n<HOLD>,0,1\n"), "hold-first")
    assert (d.row, d.column) == (2, "maingloss")
    d = one(plan_text("maingloss,framestart,frameend,ndomarm\nINDEX,2,3,\nNICHT,0,1,<HOLD>\n"), "hold-first")
    assert (d.row, d.column) == (2, "ndomarm")


def test_absolute_with_ignore_gloss_duration_uses_recorded_lengths() -> None:
    r = plan_text("maingloss,framestart,frameend\nINDEX,0,0.1\nNICHT,2,2.1\n", ignore_gloss_duration=True)
    assert spans(r) == [(0.0, 0.8), (2.0, 3.0)]


def test_both_timings_agreeing_is_relative_and_contradicting_is_an_error() -> None:
    head = "maingloss,framestart,frameend,duration,transition\nINDEX,0,0.2,0.2,0\n"
    ok = plan_text(head + "NICHT,0,0,0.2,0.5\n")
    assert ok.ok and ok.mode == "relative"
    bad = plan_text(head + "NICHT,3,4,0.2,0.5\n")
    d = one(bad, "mode-conflict")
    assert (d.row, d.column) == (2, "framestart") and "disagree" in d.message and "--absolute" in d.hint
    forced = plan_text("maingloss,framestart,frameend,duration,transition\nINDEX,0,0.2,0.2,0\n"
                       "NICHT,3,4,0.2,0.5\n", mode="absolute")
    assert forced.ok and spans(forced) == [(0.0, 0.2), (3.0, 4.0)]


# -- glosses ----------------------------------------------------------------------------------
def test_unknown_gloss_names_row_gloss_and_nearest() -> None:
    d = one(plan_text("maingloss\nINDEX\nINDX\n"), "unknown-gloss")
    assert (d.row, d.line, d.column, d.value) == (2, 3, "maingloss", "INDX")
    assert "'INDX'" in d.message and "INDEX" in d.hint


def test_unknown_arm_gloss_names_its_column() -> None:
    d = one(plan_text("maingloss,domarm\nINDEX,\nNICHT,HAUSS\n"), "unknown-gloss")
    assert (d.row, d.column) == (2, "domarm") and "HAUS" in d.hint


def test_compound_parts_share_the_row_span() -> None:
    r = plan_text("maingloss,duration,transition\nnum:1-5,2.0,0.5\nINDEX,0.8,0.2\n")
    assert r.ok
    p1, p5, idx = r.plan.rows
    assert (p1.gloss, p5.gloss) == (GlossRef("num", "1"), GlossRef("num", "5"))
    assert (p1.part, p5.part, p1.parts, idx.part) == (0, 1, 2, None)
    assert p1.span == p5.span == (0.5, 2.5)
    # slots proportional to the recordings (38 and 37 frame intervals), each part plays 70 %
    slot1 = 2.0 * 38 / 75
    assert p1.start == 0.5 and p1.end == pytest.approx(0.5 + PART_FILL * slot1)
    assert p5.start == pytest.approx(0.5 + slot1)
    assert p5.end == pytest.approx(2.5 - (1 - PART_FILL) * (2 - slot1))
    assert p5.transition == pytest.approx((1 - PART_FILL) * slot1)
    assert idx.start == pytest.approx(2.7)  # the next row follows the whole span
    parts = [e for e in r.to_dict()["rows"] if e["row"] == 1]
    assert [(e["gloss"], e["part_of"]) for e in parts] == [("num:1-5", None), ("num:1", 1), ("num:5", 1)]
    assert parts[0]["start"] == 0.5 and parts[0]["end"] == 2.5


def test_compound_at_100_percent_plays_each_part_at_recorded_speed() -> None:
    r = plan_text("maingloss,duration\nnum:1-5-9-7,100%\n")
    assert [p.speed for p in r.plan.rows] == pytest.approx([1.0] * 4)


def test_a_gloss_with_dashes_in_the_dictionary_is_not_split() -> None:
    lex = example_lexicon()
    frames = {str(g): lex.nominal(g).frames for g in lex.glosses()} | {"num:1-5": 61}
    from converter.timeline.lexicon import TableLexicon

    r = plan_text("maingloss\nnum:1-5\n", TableLexicon(frames))
    assert [(str(p.gloss), p.part) for p in r.plan.rows] == [("num:1-5", None)]


def test_unknown_compound_part_is_an_error() -> None:
    d = one(plan_text("maingloss\nnum:1-5-Q\n"), "unknown-gloss")
    assert d.row == 1 and "'Q'" in d.message


def test_arm_overrides_and_arm_holds() -> None:
    r = plan_text("maingloss,duration,transition,domarm,ndomarm\nINDEX,1.0,0,,\n<HOLD>,100%,0.5,NICHT,\n"
                  "HAUS,0.6,0.2,<HOLD>,INDEX\n")
    assert r.ok
    hold, haus = r.plan.rows[1], r.plan.rows[2]
    assert hold.hold and spans(r)[1] == (1.5, 2.5)  # 100% of the arm's gloss (NICHT, 1 s)
    (arm,) = hold.arms
    assert (arm.side, arm.gloss, arm.hold, arm.start, arm.end, arm.speed) == (
        "dom", GlossRef("signs", "NICHT"), False, 1.5, 2.5, 1.0)
    assert [(a.side, a.hold, a.text) for a in haus.arms] == [("dom", True, "<HOLD>"),
                                                             ("ndom", False, "INDEX")]
    assert haus.arms[1].speed == pytest.approx(0.8 / 0.6)


def test_inflections_by_group_and_without_inflection() -> None:
    text = "maingloss,headrotx,headroty,headrotz\nINDEX,0.1,0.2,0.3\nNICHT,,,\n"
    r = plan_text(text)
    assert [dict(p.inflections) for p in r.plan.rows] == [{"headrot": (0.1, 0.2, 0.3)}, {}]
    assert [e["inflections"] for e in r.to_dict()["rows"]] == [["headrot"], []]
    r = plan_text(text.replace("0.2", ""), without_inflection=True)  # partial group: skipped, no error
    assert r.ok and all(p.inflections == {} for p in r.plan.rows)


def test_partly_filled_group_is_an_error_not_a_crash() -> None:
    # upstream crashes on this
    r = plan_text("maingloss,headrotx,headroty,headrotz\nINDEX,0.1,,0.3\n")
    d = one(r, "partial-group")
    assert (d.row, d.column, r.plan) == (1, "headroty", None)


def test_hold_first_is_an_error_not_a_crash() -> None:
    r = plan_text("maingloss,duration\n<HOLD>,0.5\nINDEX,0.5\n")
    d = one(r, "hold-first")
    assert (d.row, d.column, r.plan) == (1, "maingloss", None)


# -- warnings and limits ----------------------------------------------------------------------
def test_speeds_far_beyond_the_recording_warn() -> None:
    r = plan_text("maingloss,duration\nINDEX,0.2\nNICHT,0.5\n")
    d = one(r, "too-fast")
    assert r.ok and (d.severity, d.row, d.column, d.value) == ("warning", 1, "duration", "0.2")
    assert "4.0x" in d.message


def test_a_plan_longer_than_a_day_is_an_error() -> None:
    text = "maingloss,duration,transition\n" + "INDEX,50,50\n" * 900
    d = one(plan_text(text), "too-long")
    assert d.row == 900 and "86400 s" in d.message


def test_without_a_lexicon_seconds_plan_and_percent_rows_say_what_is_missing() -> None:
    table = read_mms("maingloss,duration,transition\nANYTHING,0.5,0.1\n")
    r = plan_mms(table, None)
    assert r.ok and spans(r) == [(0.1, 0.6)] and math.isnan(r.plan.rows[0].speed)
    assert r.to_dict()["rows"][0]["speed"] is None
    r = plan_mms(read_mms("maingloss,duration\nANYTHING,80%\n"), None)
    d = one(r, "needs-nominal")
    assert (d.row, d.column, d.value) == (1, "duration", "80%") and "--dictionary" in d.hint


def test_bad_mode_option_is_an_error_value() -> None:
    assert one(plan_text("maingloss\nINDEX\n", mode="sideways"), "bad-option").row is None


def test_json_shape() -> None:
    r = plan_text("maingloss,duration\nINDEX,0.5\nINDX,0.5\n")
    d = r.to_dict()
    assert set(d) >= {"rows", "duration", "errors", "warnings"}
    assert d["rows"] == [] and d["duration"] is None and d["errors"][0]["row"] == 2
    ok = plan_text("maingloss,duration\nINDEX,0.8\n<HOLD>,0.2\n").to_dict()
    assert set(ok["rows"][0]) >= {"row", "gloss", "class", "start", "end", "speed", "hold", "inflections",
                                  "part_of"}
    assert [(e["gloss"], e["class"], e["hold"]) for e in ok["rows"]] == [("INDEX", "signs", False),
                                                                          ("<HOLD>", None, True)]
    json.dumps(ok)


def test_fingerspelling_fallback_for_unknown_glosses() -> None:
    r = plan_text("maingloss,duration\nABBA,100%\nINDEX,0.8\n", unknown="fingerspell")
    assert r.ok
    spelled = [p for p in r.plan.rows if p.row == 1]
    assert [str(p.gloss) for p in spelled] == ["fa:A", "fa:B", "fa:B", "fa:A"]
    assert [p.speed for p in spelled] == pytest.approx([1.0] * 4)
    d = one(r, "fingerspelled")
    assert (d.severity, d.row, d.column, d.value) == ("warning", 1, "maingloss", "ABBA")
    # a letter the dictionary lacks: still the unknown-gloss error, with its nearest glosses
    bad = plan_text("maingloss\nXYZ\n", unknown="fingerspell")
    assert one(bad, "unknown-gloss").value == "XYZ"
    assert one(plan_text("maingloss\nINDEX\n", unknown="guess"), "bad-option").value == "guess"
