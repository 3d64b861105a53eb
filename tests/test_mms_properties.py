"""Property: every input, however broken, gives either a plan or structured errors; nothing else."""

from __future__ import annotations

import json
import math
import os

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mms_lexicon import example_lexicon

from converter.mms.columns import ALL_COLUMNS
from converter.pipeline import PlanOptions, check
from converter.timeline.planner import PlanResult

KEYS = {"severity", "code", "row", "line", "column", "value", "message", "hint"}
LEXICON = example_lexicon()
OPTIONS = st.builds(PlanOptions, mode=st.sampled_from(["auto", "relative", "absolute"]),
                    ignore_gloss_duration=st.booleans(), without_inflection=st.booleans())


def assert_well_formed(result: PlanResult) -> None:
    assert isinstance(result, PlanResult)
    if result.plan is None:
        assert result.errors, "no plan must mean at least one error"
    else:
        assert result.errors == []
        plan = result.plan
        assert math.isfinite(plan.duration) and plan.duration >= 0
        for p in plan.rows:
            assert math.isfinite(p.start) and math.isfinite(p.end) and p.end > p.start >= 0
            assert p.row >= 1 and p.line >= 2
    for d in result.errors + result.warnings:
        data = d.to_dict()
        assert set(data) == KEYS and data["severity"] in ("error", "warning")
        assert data["message"] and isinstance(data["code"], str)
        assert data["row"] is None or data["row"] >= 1
    json.dumps(result.to_dict(), allow_nan=False)


# MMS_FUZZ_EXAMPLES=5000 for a long local run; CI keeps it quick.
SETTINGS = settings(max_examples=int(os.environ.get("MMS_FUZZ_EXAMPLES", "150")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(data=st.binary(max_size=400), options=OPTIONS)
def test_arbitrary_bytes(data: bytes, options: PlanOptions) -> None:
    assert_well_formed(check(data, LEXICON, options))


@SETTINGS
@given(text=st.text(max_size=300), options=OPTIONS)
def test_arbitrary_text(text: str, options: PlanOptions) -> None:
    # one-line texts may name files: only the path branch could differ, and it must be well formed too
    assert_well_formed(check(text, LEXICON, options))


GLOSSES = st.sampled_from(["INDEX", "NICHT", "HAUS", "fa:A", "num:1-5", "num:1-X", "<HOLD>", "<hold>", "",
                           "INDX", "gest:PAUSENPOSITION", "  INDEX ", "a:b:c", ":", "num:"])
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(lambda x: f"{x}"),
    st.integers(-5, 5000).map(str),
    st.floats(0, 100, width=32).map(lambda x: f"{x:.2f}".replace(".", ",")),
    st.integers(-10, 2000).map(lambda x: f"{x}%"),
    st.sampled_from(["", " ", "%", "abc", "1e400", "0", "0.0", "-0", '"1,5"', "1.2.3"]),
)
HEADERS = st.lists(st.one_of(st.sampled_from(ALL_COLUMNS + ("domgloss", "ndomgloss", "q", "", "MainGloss ")),
                             st.text(max_size=8)), min_size=1, max_size=12)


@st.composite
def tables(draw) -> str:
    header = draw(HEADERS)
    sep = draw(st.sampled_from([",", ";", "\t"]))
    n = draw(st.integers(0, 8))
    lines = [sep.join(header)]
    for _ in range(n):
        width = draw(st.integers(0, len(header) + 2))
        cells = [draw(GLOSSES) if k == 0 or header[k % len(header)] in ("maingloss", "domarm", "ndomarm")
                 else draw(NUMBERS) for k in range(width)]
        lines.append(sep.join(cells))
    eol = draw(st.sampled_from(["\n", "\r\n"]))
    return ("\ufeff" if draw(st.booleans()) else "") + eol.join(lines) + eol


@SETTINGS
@given(text=tables(), options=OPTIONS)
def test_random_tables(text: str, options: PlanOptions) -> None:
    assert_well_formed(check(text, LEXICON, options))
    assert_well_formed(check(text.encode("utf-8"), None, options))


@SETTINGS
@given(rows=st.lists(st.tuples(st.sampled_from(["INDEX", "NICHT", "HAUS", "num:1-5", "<HOLD>"]),
                               st.floats(0.05, 5), st.floats(0, 2)), min_size=1, max_size=20))
def test_valid_relative_tables_always_plan_in_order(rows) -> None:
    if rows[0][0] == "<HOLD>":
        rows[0] = ("INDEX",) + rows[0][1:]
    text = "maingloss,duration,transition\n" + "".join(f"{g},{d!r},{t!r}\n" for g, d, t in rows)
    result = check(text, LEXICON)
    assert_well_formed(result)
    assert result.ok, [str(d) for d in result.errors]
    planned = result.plan.rows
    assert all(b.start >= a.end - 1e-9 for a, b in zip(planned[:-1], planned[1:], strict=True))
    assert result.plan.duration == max(p.span[1] if p.span else p.end for p in planned)
    assert sorted({p.row for p in planned}) == list(range(1, len(rows) + 1))


@SETTINGS
@given(rows=st.lists(st.tuples(st.sampled_from(["INDEX", "NICHT", "fa:A", "num:1-5"]), st.floats(0, 5),
                               st.floats(0.05, 5)), min_size=1, max_size=15),
       sep=st.sampled_from([",", ";"]))
def test_valid_absolute_tables_keep_their_times(rows, sep) -> None:
    t, lines, expected = 0.0, [], []
    for gloss, gap, length in rows:
        start, end = t + gap, t + gap + length
        cells = [gloss, repr(start), repr(end)]
        lines.append(sep.join(c.replace(".", ",") if sep == ";" else c for c in cells))
        expected.append((start, end))
        t = end
    result = check(sep.join(["maingloss", "framestart", "frameend"]) + "\n" + "\n".join(lines), LEXICON)
    assert_well_formed(result)
    assert result.ok and result.mode == "absolute", [str(d) for d in result.errors]
    got = {}
    for p in result.plan.rows:
        got[p.row] = p.span or (p.start, p.end)
    assert [got[k] for k in sorted(got)] == expected
