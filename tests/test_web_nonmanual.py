"""The editor's non-manual controls (Inflections tab) and the timeline's non-manual lane, against
the real server in headless Chromium."""

from __future__ import annotations

import pytest
from test_web_editor import editor, paste, wait_realized  # noqa: F401  (fixture)
from test_web_support import example, live_server, web_build  # noqa: F401  (fixtures)

pytestmark = pytest.mark.e2e

NEGATION = (
    "maingloss,duration,transition,head,brows\n"
    "gest:PAUSENPOSITION,100%,0.2,,\nINDEX,100%,0.3,,\nnum:5,100%,0.3,shake,furrow\nNICHT,100%,0.3,shake,furrow\n"
)


def spans(page) -> list[dict]:
    return page.evaluate("window.mmsEditor.player.animation.nonmanuals")


def test_lane_shows_the_spans_and_selecting_one_edits_its_rows(editor):  # noqa: F811
    paste(editor, NEGATION)
    wait_realized(editor)
    lane = editor.locator(".tl-nm .tl-span")
    assert lane.count() == 2
    assert sorted(lane.evaluate_all("els => els.map(e => e.dataset.channel + ':' + e.dataset.rows)")) == [
        "brows:3,4", "head:3,4"]
    editor.locator('.tl-span[data-channel="brows"]').click()
    assert editor.locator('input[data-range="from"]').input_value() == "3"
    assert editor.locator('input[data-range="to"]').input_value() == "4"
    editor.select_option('select[data-column="brows"]', "raise")
    wait_realized(editor, 2)
    lines = editor.evaluate("window.mmsEditor.doc.text").splitlines()
    assert lines[3].endswith("shake,raise") and lines[4].endswith("shake,raise")
    got = {(s["channel"], s["value"], tuple(s["rows"])) for s in spans(editor)}
    assert got == {("brows", "raise", (3, 4)), ("head", "shake 0.2 rad 2.5 Hz", (3, 4))}


def test_controls_keep_rows_valid_and_widen_to_a_range(editor):  # noqa: F811
    paste(editor, "maingloss,duration,transition,gazex\n"
          "INDEX,100%,0.3,0.3\nNICHT,100%,0.3,\nINDEX,100%,0.3,\n")
    wait_realized(editor)
    editor.click("[data-tab=table]")
    editor.click('.mms-table tbody tr[data-row="1"] td.rownum')
    editor.click("[data-side=tuning]")
    editor.fill('input[data-range="to"]', "2")
    editor.dispatch_event('input[data-range="to"]', "change")
    # a gaze target empties the angle it conflicts with, on both rows
    editor.select_option('select[data-column="gaze"]', "domhand")
    # one hip axis fills the other two (all or nothing)
    editor.fill('input[data-column="hiproty"]', "0.2")
    editor.dispatch_event('input[data-column="hiproty"]', "change")
    wait_realized(editor, 2)
    editor.wait_for_function("window.mmsEditor.state.valid && !window.mmsEditor.state.busy")
    doc = editor.evaluate("window.mmsEditor.doc.text").splitlines()
    header = doc[0].split(",")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in doc[1:]]
    assert [r["gaze"] for r in rows] == ["domhand", "domhand", ""]
    assert [r["gazex"] for r in rows] == ["", "", ""]
    hips = [(r["hiprotx"], r["hiproty"], r["hiprotz"]) for r in rows]
    assert hips == [("0", "0.2", "0"), ("0", "0.2", "0"), ("", "", "")]
    editor.wait_for_function("window.mmsEditor.player.animation.nonmanuals.length === 2")
    assert {(s["channel"], tuple(s["rows"])) for s in spans(editor)} == {("gaze", (1, 2)), ("hips", (1, 2))}
    # the head channel's qualifiers wait for a head value
    assert editor.locator('input[data-column="headrate"]').is_disabled()
    editor.select_option('select[data-column="head"]', "nod")
    assert not editor.locator('input[data-column="headrate"]').is_disabled()
    assert editor.locator('input[data-column="headrate"]').get_attribute("placeholder") == "2"
