"""The non-manual extension's columns (converter/mms/nonmanual.py): read, checked, planned, printed."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from mms_lexicon import example_lexicon

from converter.mms import read_mms
from converter.mms.nonmanual import BY_NAME, EMOTIONS, NONMANUAL_COLUMNS, SPEC, Choice, nonmanual_schema
from converter.nonmanual.recipes import EMOTION_UNITS, MARKER_UNITS
from converter.pipeline import check
from converter.timeline.planner import PlanOptions
from mms_player.cli.check import print_result

ROOT = Path(__file__).resolve().parent.parent


def diags(text: str, code: str | None = None):
    t = read_mms(text)
    return [d for d in t.diagnostics if code is None or d.code == code], t


def test_values_are_read_case_insensitive_with_numbers_and_vectors() -> None:
    t = read_mms("maingloss,emotion,emotionintensity,brows,head,headrate,gazex,hiprelocx,hiprelocy,"
                 "hiprelocz\nINDEX,Happy,\"0,5\",RAISE,shake,3,0.2,1,0,-2\nNICHT,,,,,,,,,\n")
    assert t.ok, [str(d) for d in t.diagnostics]
    assert t.rows[0].nonmanuals == {"hipreloc": (1.0, 0.0, -2.0), "emotion": "happy", "emotionintensity": 0.5,
                                    "brows": "raise", "head": "shake", "headrate": 3.0, "gazex": 0.2}
    assert t.rows[1].nonmanuals == {}  # empty cells: nothing


def test_a_misspelt_value_is_an_error_with_row_column_and_did_you_mean() -> None:
    (d,), _ = diags("maingloss,brows\nINDEX,raise\nNICHT,rasie\n", "unknown-value")
    assert (d.row, d.line, d.column, d.value) == (2, 3, "brows", "rasie")
    assert d.hint == "did you mean raise?" and "raise, furrow" in d.message
    (d,), _ = diags("maingloss,emotion\nINDEX,joyful\n", "unknown-value")
    assert d.hint.startswith("use one of neutral, happy")  # nothing close: the whole list


@pytest.mark.parametrize("cell", ["1.5", "-0.1"])
def test_intensity_outside_0_to_1_is_out_of_range(cell: str) -> None:
    (d,), _ = diags(f"maingloss,emotion,emotionintensity\nINDEX,sad,{cell}\n", "out-of-range")
    assert (d.row, d.column, d.value) == (1, "emotionintensity", cell) and "0..1" in d.message


def test_bad_numbers_and_unit_mixups_name_the_cell() -> None:
    (d,), _ = diags("maingloss,head,headrate\nINDEX,nod,fast\n", "bad-number")
    assert (d.row, d.column) == (1, "headrate")
    (d,), _ = diags("maingloss,head,headamplitude\nINDEX,nod,15\n", "out-of-range")  # degrees for radians
    assert d.column == "headamplitude" and "radians" in d.hint


@pytest.mark.parametrize(("header", "cells", "column"), [
    ("gaze,gazex", "left,0.3", "gazex"),
    ("gaze,gazey", "domhand,0.1", "gazey"),
    ("eyes,gaze", "closed,addressee", "gaze"),
    ("eyes,gazex", "closed,0.2", "gazex"),
])
def test_conflicting_cells_in_one_row_are_errors(header: str, cells: str, column: str) -> None:
    (d,), _ = diags(f"maingloss,{header}\nINDEX,{cells}\n", "conflict")
    assert (d.row, d.column) == (1, column) and "contradict" in d.message


def test_a_qualifier_without_its_value_is_an_error() -> None:
    (d,), _ = diags("maingloss,head,headrate\nINDEX,,2\n", "orphan-value")
    assert (d.row, d.column) == (1, "headrate") and "head" in d.hint
    (d,), _ = diags("maingloss,emotionintensity\nINDEX,0.5\n", "orphan-value")
    assert d.column == "emotionintensity"


def test_hip_groups_are_all_or_nothing_like_upstreams_groups() -> None:
    (d,), _ = diags("maingloss,hiprotx,hiproty,hiprotz\nINDEX,0,0.2,\n", "partial-group")
    assert (d.row, d.column) == (1, "hiprotz")
    (d,), _ = diags("maingloss,hiprotx,hiproty\nINDEX,0,0.2\n", "incomplete-group")
    assert d.severity == "error" and d.column == "hiprotz"
    (d,), _ = diags("maingloss,hiprelocx,hiprelocy,hiprelocz\nINDEX,0,0,45\n", "out-of-range")
    assert d.column == "hiprelocz" and "centimetres" in d.hint


def test_a_misspelt_header_gets_did_you_mean_the_extension_column() -> None:
    (d,), _ = diags("maingloss,emotoin\nINDEX,happy\n", "unknown-column")
    assert d.hint == "did you mean emotion?"


def test_without_inflection_drops_the_hips_but_keeps_the_markers() -> None:
    t = read_mms("maingloss,brows,hiprotx,hiproty,hiprotz\nINDEX,furrow,0,0.3,0\n", inflections=False)
    assert t.rows[0].nonmanuals == {"brows": "furrow"}


def test_the_plan_carries_them_and_check_shows_them() -> None:
    text = ("maingloss,duration,head,brows,hiprotx,hiproty,hiprotz\n"
            "INDEX,0.5,shake,furrow,0,0.2,0\nNICHT,0.5,,,,,\n")
    r = check(text, example_lexicon())
    assert r.ok
    assert dict(r.plan.rows[0].nonmanuals) == {"hiprot": (0.0, 0.2, 0.0), "brows": "furrow", "head": "shake"}
    rows = json.loads(json.dumps(r.to_dict()))["rows"]
    assert rows[0]["nonmanuals"] == {"hiprot": [0.0, 0.2, 0.0], "brows": "furrow", "head": "shake"}
    assert rows[1]["nonmanuals"] == {}
    out = io.StringIO()
    print_result(r, out)
    assert "hiprot,brows=furrow,head=shake" in out.getvalue()
    noinfl = check(text, example_lexicon(), PlanOptions(without_inflection=True))
    assert dict(noinfl.plan.rows[0].nonmanuals) == {"brows": "furrow", "head": "shake"}


def test_every_value_has_a_recipe_and_every_recipe_a_value() -> None:
    assert set(EMOTION_UNITS) == set(EMOTIONS)
    for channel, recipes in MARKER_UNITS.items():
        spec = BY_NAME[channel]
        assert isinstance(spec, Choice) and set(recipes) == set(spec.values), channel


def test_the_editors_copy_of_the_schema_is_current() -> None:
    """The non-manual part of web/src/generated/mms-schema.json (written by scripts/mms_schema.py)."""
    path = ROOT / "web" / "src" / "generated" / "mms-schema.json"
    copy = json.loads(path.read_text(encoding="utf-8"))["nonmanual"]
    assert copy == json.loads(json.dumps(nonmanual_schema()))
    names = [c for s in copy["columns"] for c in (s["columns"] if s["kind"] == "vector" else [s["name"]])]
    assert tuple(names) == NONMANUAL_COLUMNS and len(SPEC) == len(copy["columns"])
