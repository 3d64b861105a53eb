"""The editor page against the real server: paste and play, diagnostics on row and cell, pure seeking,
inflection sliders that move the hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_web_support import example, grab, live_server, web_build  # noqa: F401  (fixtures)

from converter.realize import LEAD_OUT

pytestmark = pytest.mark.e2e

PLAYING_EXAMPLE = "HandReloc-INDEX-X9.mms.csv"


@pytest.fixture
def editor(browser, live_server):  # noqa: F811
    page = browser.new_page(viewport={"width": 1400, "height": 860})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{live_server}/")
    page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=30_000)
    yield page
    page.close()
    assert not errors, f"errors in the page: {errors}"


def paste(page, text: str) -> None:
    """Types the MMS into the CSV view the way a paste does (one input event)."""
    page.click("[data-tab=text]")
    page.fill("textarea.csv-text", text)


def wait_realized(page, count: int = 1) -> None:
    page.wait_for_function(f"window.mmsEditor.state.realized >= {count}", timeout=30_000)


def test_pasted_example_plays(editor):
    paste(editor, example(PLAYING_EXAMPLE))
    wait_realized(editor)
    editor.wait_for_function("!window.mmsEditor.player.paused || window.mmsEditor.player.currentTime > 0")
    duration = editor.evaluate("window.mmsEditor.player.duration")
    rows = editor.evaluate("window.mmsEditor.player.rows")
    assert duration > 1 and len(rows) == 9
    assert editor.locator(".tl-block").count() == 9
    a = grab(editor, rows[0]["start"] + 0.05)
    b = grab(editor, rows[4]["start"] + 0.1)
    changed = np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 24
    ys, xs = np.nonzero(changed)
    assert changed.sum() > 200, "the avatar does not move between the two times"
    h, w = changed.shape
    # The change is in the avatar's area: the middle of the view, not its edges or the background.
    assert w * 0.2 < xs.mean() < w * 0.8 and h * 0.1 < ys.mean() < h * 0.9


def test_broken_mms_marks_row_and_cell(editor):
    text = "maingloss,duration,transition\nINDEX,100%,0.5\nINDEX,-3,0.5\nINDEX,100%,0.5\n"
    paste(editor, text)
    editor.wait_for_function("window.mmsEditor.state.checks >= 1"
                             " && window.mmsEditor.state.lastDiagnostics.length > 0")
    diags = editor.evaluate("window.mmsEditor.state.lastDiagnostics")
    bad = [d for d in diags if d["severity"] == "error"]
    assert bad and bad[0]["row"] == 2 and bad[0]["column"] == "duration"
    # The gutter of the text view marks spreadsheet line 3; the table marks row 2 and its cell.
    assert editor.locator(".gutter .ln.error").all_inner_texts() == ["3"]
    editor.click("[data-tab=table]")
    row = editor.locator('.mms-table tbody tr[data-row="2"]')
    assert "has-error" in row.get_attribute("class")
    cell = row.locator('td[data-col="duration"]')
    assert "has-error" in cell.get_attribute("class")
    assert "duration" in cell.get_attribute("title")
    assert editor.locator(".mms-table td.has-error").count() == 1
    assert editor.locator('.mms-table tbody tr[data-row="1"].has-error').count() == 0
    # Fixing the cell in the table clears the marks and plays.
    cell.locator("input").fill("0.8")
    wait_realized(editor)
    editor.wait_for_function("document.querySelectorAll('.mms-table .has-error').length === 0")
    assert "INDEX,0.8,0.5" in editor.evaluate("window.mmsEditor.doc.text")


def test_seeking_twice_gives_the_same_pixels(editor):
    paste(editor, example(PLAYING_EXAMPLE))
    wait_realized(editor)
    duration = editor.evaluate("window.mmsEditor.player.duration")
    t = duration * 0.41
    first = grab(editor, t)
    grab(editor, duration * 0.8)
    grab(editor, 0.0)
    again = grab(editor, t)
    assert np.array_equal(first, again)


def test_slider_moves_the_hand_in_the_next_frame(editor):
    paste(editor, "maingloss,duration,transition\nINDEX,100%,0.3\nINDEX,100%,0.3\n")
    wait_realized(editor)
    rows = editor.evaluate("window.mmsEditor.player.rows")
    t = (rows[1]["start"] + rows[1]["end"]) / 2
    editor.evaluate(f"window.mmsEditor.player.pause(); window.mmsEditor.player.seek({t})")
    before = np.array(editor.evaluate("window.mmsEditor.player.jointWorldPosition('hand_r')"))
    editor.click("[data-tab=table]")
    editor.click('.mms-table tbody tr[data-row="2"] td.rownum')
    editor.click("[data-side=tuning]")
    slider = editor.locator('input[type=range][data-column="domhandrelocy"]')
    slider.evaluate("(el) => { el.value = '12'; el.dispatchEvent(new Event('input', {bubbles: true})); }")
    wait_realized(editor, 2)
    text = editor.evaluate("window.mmsEditor.doc.text")
    assert "domhandrelocy" in text.splitlines()[0]
    # The playhead is kept and the frame now drawn has the hand higher (MMS +y = up, 12 cm).
    assert editor.evaluate("window.mmsEditor.player.currentTime") == pytest.approx(t, abs=1e-6)
    after = np.array(editor.evaluate("window.mmsEditor.player.jointWorldPosition('hand_r')"))
    assert after[1] - before[1] > 0.05
    assert editor.locator('details[data-group="domhandreloc"].on').count() == 1


def test_dictionary_insert_preview_keyboard_paths_and_download(editor):
    editor.fill(".dict-search", "NICHT")
    item = editor.locator('.dict-item[data-gloss="NICHT"]')
    item.locator("button[aria-label='insert NICHT']").click()
    item.locator("button[aria-label='insert NICHT']").click()
    wait_realized(editor)
    assert [r["gloss"] for r in editor.evaluate("window.mmsEditor.player.rows")] == ["NICHT", "NICHT"]
    assert editor.locator(".mms-table tbody tr").count() == 2
    # Keyboard: space toggles, arrows step one frame while paused.
    editor.evaluate("window.mmsEditor.player.pause(); window.mmsEditor.player.seek(0.5)")
    editor.focus("body")
    editor.keyboard.press("ArrowRight")
    assert editor.evaluate("window.mmsEditor.player.currentTime") == pytest.approx(0.5 + 1 / 60, abs=1e-6)
    editor.keyboard.press("Space")
    assert editor.evaluate("window.mmsEditor.player.paused") is False
    editor.keyboard.press("k")
    assert editor.evaluate("window.mmsEditor.player.paused") is True
    # Hand paths on request: the current row's dominant wrist path is drawn.
    rows = editor.evaluate("window.mmsEditor.player.rows")
    editor.click("label:has(#paths)")
    editor.evaluate(f"window.mmsEditor.player.seek({(rows[1]['start'] + rows[1]['end']) / 2})")
    editor.wait_for_function("window.mmsEditor.player.handPaths.shownRow === 2")
    assert editor.evaluate("window.mmsEditor.player.handPaths.group.children.length") >= 2
    # GLB download straight from /api/realize.
    with editor.expect_download() as info:
        editor.click("[data-download=glb]")
    assert open(info.value.path(), "rb").read(4) == b"glTF"
    # Preview one sign alone.
    item.locator("button[aria-label='preview NICHT']").click()
    editor.wait_for_function("window.mmsEditor.player.rows.length === 1")
    assert editor.evaluate("window.mmsEditor.player.duration") > 0.2


def test_mp4_dialog_defaults_eta_and_cancel(editor):
    """The MP4 button opens the export dialog (720x1280 by default); an export shows frames, fps and the
    time left, and Cancel stops the job on the server."""
    paste(editor, "maingloss,duration,transition\nINDEX,3,0.2\nNICHT,3,0.2\n")
    wait_realized(editor)
    editor.click("#download-mp4")
    dialog = editor.locator("dialog.video-dialog")
    dialog.wait_for()
    assert dialog.locator("select[name=size]").input_value() == "720x1280"
    assert "frames" in dialog.locator(".eta").inner_text()
    dialog.locator("select[name=size]").select_option("540x960")
    dialog.locator("select[name=fps]").select_option("24")
    frames = math.ceil((6.4 + LEAD_OUT) * 24)  # the rows, then the return to rest
    assert dialog.locator(".eta").inner_text().startswith(f"{frames} frames")
    with editor.expect_response(lambda r: "/api/video" in r.url and r.request.method == "POST") as started:
        dialog.locator("[data-act=start]").click()
    job = started.value.json()
    assert (job["width"], job["height"], job["fps"]) == (540, 960, 24)
    eta = "document.querySelector('dialog.video-dialog .eta').textContent"
    editor.wait_for_function(f"{eta}.includes('left')", timeout=120_000)
    with editor.expect_response(lambda r: r.request.method == "DELETE") as cancelled:
        dialog.locator("[data-act=cancel]").click()
    assert cancelled.value.json()["cancel_requested"] is True
    editor.wait_for_function(f"{eta} === 'Cancelled.'", timeout=60_000)
    dialog.locator("[data-act=cancel]").click()
    assert editor.locator("dialog.video-dialog").count() == 0
