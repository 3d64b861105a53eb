"""The editor as people use it (issue 15): phones and narrow windows, previews that keep the document,
stale marking, diagnostics, arm lanes, one request per edit, sharing links, dictionary search, a
sticky gloss column, and accessibility (axe-core, WCAG 2.1 A and AA) on the editor and a widget page."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_web_support import example, live_server, other_origin, web_build  # noqa: F401  (fixtures)

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parent.parent
AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"
WCAG_A_AA = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"]
PLAYING_EXAMPLE = "HandReloc-INDEX-X9.mms.csv"
TWO_ROWS = "maingloss,duration,transition\nINDEX,100%,0.3\nNICHT,100%,0.3\n"


def open_editor(browser, server: str, width: int = 1400, height: int = 860, url: str = "/"):
    page = browser.new_page(viewport={"width": width, "height": height})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{server}{url}")
    page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=30_000)
    return page, errors


@pytest.fixture
def editor(browser, live_server):  # noqa: F811
    page, errors = open_editor(browser, live_server)
    yield page
    page.close()
    assert not errors, f"errors in the page: {errors}"


def load(page, text: str, realized: int = 1) -> None:
    page.evaluate("(t) => window.mmsEditor.setText(t)", text)
    page.wait_for_function(f"window.mmsEditor.state.realized >= {realized}", timeout=60_000)


def wait_checked(page, count: int) -> None:
    page.wait_for_function(f"window.mmsEditor.state.checks >= {count}", timeout=60_000)


# The head's box on screen: the head joint's neighbourhood (a box 20 cm wide and deep, from 8 cm below
# the joint, the chin, to 16 cm above it, the top of the head) projected with the player's camera.
HEAD_BOX_JS = """() => {
  const p = window.mmsEditor.player;
  const head = p.jointWorldPosition('head');
  p.camera.updateMatrixWorld();
  const V = p.camera.matrixWorldInverse.elements, P = p.camera.projectionMatrix.elements;
  const mul = (m, v) => [0, 1, 2, 3].map((r) =>
    m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * v[3]);
  const rect = p.canvas.getBoundingClientRect();
  const xs = [], ys = [];
  for (const dx of [-0.1, 0.1]) for (const dy of [-0.08, 0.16]) for (const dz of [-0.1, 0.1]) {
    const c = mul(P, mul(V, [head[0] + dx, head[1] + dy, head[2] + dz, 1]));
    xs.push(rect.left + ((c[0] / c[3] + 1) / 2) * rect.width);
    ys.push(rect.top + ((1 - c[1] / c[3]) / 2) * rect.height);
  }
  return {left: Math.min(...xs), right: Math.max(...xs), top: Math.min(...ys), bottom: Math.max(...ys),
          canvas: {left: rect.left, right: rect.right, top: rect.top, bottom: rect.bottom}};
}"""

# What is on top at each point of a grid over the head box: the canvas, or something covering it.
COVER_JS = """(box) => {
  const canvas = window.mmsEditor.player.canvas;
  const covering = [];
  for (let i = 0; i <= 8; i++) for (let j = 0; j <= 8; j++) {
    const x = box.left + ((box.right - box.left) * i) / 8, y = box.top + ((box.bottom - box.top) * j) / 8;
    const top = document.elementFromPoint(x, y);
    const what = top ? top.tagName + '.' + top.className : 'nothing';
    if (top !== canvas) covering.push(`${what} at ${x | 0},${y | 0}`);
  }
  return covering;
}"""


@pytest.mark.parametrize(("width", "height"), [(320, 640), (390, 844), (768, 1024), (1280, 800)])
def test_layout_fits_the_width_player_first_and_nothing_covers_the_face(browser, live_server, width, height):  # noqa: F811
    page, errors = open_editor(browser, live_server, width, height)
    load(page, example(PLAYING_EXAMPLE))
    page.evaluate("window.mmsEditor.player.pause(); window.mmsEditor.player.seek(0)")
    # No sideways scroll: the page is as wide as the window.
    assert page.evaluate("document.documentElement.scrollWidth") <= width
    assert page.evaluate("document.body.scrollWidth") <= width
    view = page.locator(".view-wrap").bounding_box()
    assert view["x"] >= 0 and view["x"] + view["width"] <= width
    if width <= 1100:
        # One column, the player first and entirely on the first screen.
        source = page.locator(".pane.source").bounding_box()
        assert view["y"] < source["y"]
        assert view["y"] + view["height"] <= height and view["height"] >= 240
    # Every control stays inside the window (the status pill too).
    for sel in ["#status", "#play", "#cameras", "#share"]:
        box = page.locator(sel).bounding_box()
        assert box["x"] >= 0 and box["x"] + box["width"] <= width + 0.5, sel
    # The head's box is on the canvas and nothing covers it (the face carries grammar).
    box = page.evaluate(HEAD_BOX_JS)
    c = box["canvas"]
    assert c["left"] <= box["left"] and box["right"] <= c["right"]
    assert c["top"] <= box["top"] <= box["bottom"] <= c["bottom"]
    for name in ["front", "three-quarter", "side"]:
        page.click(f"[data-camera='{name}']")
        assert page.evaluate(COVER_JS, page.evaluate(HEAD_BOX_JS)) == [], name
    page.close()
    assert not errors


def test_header_height_does_not_change_with_the_status(editor):
    heights = set()
    for kind, text in [("idle", "x"), ("busy", "Updating…"), ("error", "12 errors"),
                       ("ok", "42 rows · 52.33 s · 17 warnings and a very long text that goes on and on")]:
        editor.evaluate("([k, t]) => { const s = document.getElementById('status');"
                        " s.dataset.kind = k; s.textContent = t; }", [kind, text])
        heights.add(editor.evaluate("document.querySelector('.topbar').getBoundingClientRect().height"))
    assert len(heights) == 1


def test_preview_keeps_the_document_and_play_plays_it(editor):
    load(editor, TWO_ROWS)
    text = editor.evaluate("window.mmsEditor.doc.text")
    editor.fill(".dict-search", "BAHN")
    editor.locator('.dict-item[data-gloss="BAHN"] button[aria-label="preview BAHN"]').click()
    editor.wait_for_function("window.mmsEditor.state.preview === 'BAHN'"
                             " && window.mmsEditor.player.rows.length === 1")
    assert [r["gloss"] for r in editor.evaluate("window.mmsEditor.player.rows")] == ["BAHN"]
    assert editor.evaluate("window.mmsEditor.doc.text") == text
    editor.evaluate("window.mmsEditor.player.pause()")
    editor.click("#play")
    assert [r["gloss"] for r in editor.evaluate("window.mmsEditor.player.rows")] == ["INDEX", "NICHT"]
    assert editor.evaluate("window.mmsEditor.player.paused") is False
    assert editor.locator(".tl-lane .tl-block").count() == 2
    # Space after a preview plays the document too, and an edit made during a preview shows the edit.
    editor.locator('.dict-item[data-gloss="BAHN"] button[aria-label="preview BAHN"]').click()
    editor.wait_for_function("window.mmsEditor.state.preview === 'BAHN'")
    editor.evaluate("window.mmsEditor.player.pause()")
    editor.focus("body")
    editor.keyboard.press("Space")
    assert [r["gloss"] for r in editor.evaluate("window.mmsEditor.player.rows")] == ["INDEX", "NICHT"]
    editor.locator('.dict-item[data-gloss="BAHN"] button[aria-label="preview BAHN"]').click()
    editor.wait_for_function("window.mmsEditor.state.preview === 'BAHN'")
    realized = editor.evaluate("window.mmsEditor.state.realized")
    load(editor, TWO_ROWS.replace("NICHT", "BAHN"), realized + 1)
    assert [r["gloss"] for r in editor.evaluate("window.mmsEditor.player.rows")] == ["INDEX", "BAHN"]


def test_an_invalid_mms_marks_the_old_animation_and_timeline_stale(editor):
    load(editor, TWO_ROWS)
    assert editor.get_attribute(".view-wrap", "data-stale") == "false"
    checks = editor.evaluate("window.mmsEditor.state.checks")
    editor.evaluate("(t) => window.mmsEditor.setText(t)", TWO_ROWS.replace("NICHT,100%", "NICHT,-4"))
    wait_checked(editor, checks + 1)
    editor.wait_for_function("window.mmsEditor.state.stale === true")
    assert editor.get_attribute(".view-wrap", "data-stale") == "true"
    assert editor.get_attribute("#timeline", "data-stale") == "true"
    assert editor.locator("#stale-note").is_visible() and editor.locator(".tl-stale").is_visible()
    assert editor.locator(".tl-lane .tl-block").count() == 2  # the old timeline stays, marked
    filt = editor.evaluate("getComputedStyle(window.mmsEditor.player.canvas).filter")
    assert "grayscale" in filt
    realized = editor.evaluate("window.mmsEditor.state.realized")
    load(editor, TWO_ROWS, realized + 1)
    assert editor.get_attribute(".view-wrap", "data-stale") == "false"
    assert not editor.locator("#stale-note").is_visible()


def test_diagnostics_one_numbering_sorted_short_and_on_every_cell(editor):
    reloc = ",".join(f"domhandreloc{a}" for a in ["x", "y", "z", "ax", "ay", "az", "sx", "sy", "sz"])
    text = (f"maingloss,duration,{reloc}\n"
            "INDEX,100%,,,,,,,,,\n"
            "INDEX,-3,,,,,,,,,\n"
            "INDEX,100%,3,,,,,,,,\n"
            ",100%,,,,,,,,,\n")
    editor.evaluate("(t) => window.mmsEditor.setText(t)", text)
    editor.wait_for_function("window.mmsEditor.state.lastDiagnostics.length >= 3")
    diags = editor.evaluate("window.mmsEditor.state.lastDiagnostics")
    errors = [d for d in diags if d["severity"] == "error"]
    assert [d["row"] for d in errors] == sorted(d["row"] for d in errors)
    assert len([d for d in errors if d["row"] == 4]) == 1  # an empty gloss: one error
    partial = next(d for d in errors if d["code"] == "partial-group")
    assert partial["row"] == 3
    missing = [f"domhandreloc{a}" for a in ["y", "z", "ax", "ay", "az", "sx", "sy", "sz"]]
    shown = editor.locator(".diag-msg").all_inner_texts()
    line = next(t for t in shown if "partly filled" in t)
    assert line.startswith("row 3 (line 4)")  # the table's row and the CSV gutter's line
    assert all(line.count(c + ",") + line.count(c + " ") == 1 for c in missing) and len(line) < 300
    # The partly filled group marks each empty cell of the group in its row.
    editor.click("[data-tab=table]")
    marked = editor.locator('.mms-table tbody tr[data-row="3"] td.has-error').evaluate_all(
        "(tds) => tds.map((td) => td.dataset.col)")
    assert sorted(marked) == sorted(missing)
    editor.click("[data-tab=text]")
    gutter = editor.locator(".gutter .ln.error").all_inner_texts()
    assert gutter == ["3", "4", "5"]
    assert "row 2 (line 3)" in " ".join(shown) and "row 4 (line 5)" in " ".join(shown)
    # One row: "1 row".
    realized = editor.evaluate("window.mmsEditor.state.realized")
    load(editor, "maingloss,duration\nINDEX,100%\n", realized + 1)
    assert editor.inner_text("#status").startswith("1 row ·")


def test_simultaneous_glosses_get_a_lane_per_arm(editor):
    load(editor, example("SimultaneousGlosses.mms.csv"))
    dom = editor.locator(".tl-lane.dom .tl-block")
    ndom = editor.locator(".tl-lane.ndom .tl-block")
    assert dom.count() == 5 and ndom.count() == 5
    def lane(loc):
        return loc.evaluate_all("(bs) => bs.map((b) =>"
                                " [b.dataset.row, b.textContent, b.classList.contains('hold')])")

    assert lane(dom) == [["1", "ZUG", False], ["2", "INDEX", False], ["3", "KOELN", False],
                         ["4", "<HOLD>", True], ["5", "KOMMEN(-von-hinten)", False]]
    assert lane(ndom)[1] == ["2", "<HOLD>", True] and lane(ndom)[3] == ["4", "ZUG", False]
    assert lane(ndom)[4] == ["5", "<HOLD>", True]
    # While row 2 plays, the dominant lane's INDEX block is the active one.
    rows = editor.evaluate("window.mmsEditor.player.rows")
    mid = (rows[1]["start"] + rows[1]["end"]) / 2
    editor.evaluate(f"window.mmsEditor.player.pause(); window.mmsEditor.player.seek({mid})")
    assert editor.locator(".tl-lane.dom .tl-block.active").inner_text() == "INDEX"
    # An MMS without arm columns keeps the single lane.
    load(editor, TWO_ROWS, editor.evaluate("window.mmsEditor.state.realized") + 1)
    assert editor.locator(".tl-lane.dom").is_hidden()
    assert editor.locator(".tl-lane:not(.arm) .tl-block").count() == 2


def test_one_request_per_edit_returns_animation_diagnostics_and_paths(editor):
    load(editor, TWO_ROWS.replace("INDEX,100%", "fa:A-B,100%"))
    urls: list[str] = []
    editor.on("request", lambda r: urls.append(r.url) if "/api/" in r.url else None)
    realized = editor.evaluate("window.mmsEditor.state.realized")
    editor.click("[data-tab=table]")
    editor.click('.mms-table tbody tr[data-row="2"] td.rownum')
    editor.click("[data-side=tuning]")
    slider = editor.locator('input[type=range][data-column="domhandrelocy"]')
    slider.evaluate("(el) => { el.value = '10'; el.dispatchEvent(new Event('input', {bubbles: true})); }")
    editor.wait_for_function(f"window.mmsEditor.state.realized >= {realized + 1}")
    assert len(urls) == 1 and "/api/edit" in urls[0], urls
    # The hand paths come in the same answer when shown.
    urls.clear()
    editor.click("label:has(#paths)")
    editor.wait_for_function(f"window.mmsEditor.state.realized >= {realized + 2}")
    assert len(urls) == 1 and "paths=1" in urls[0]
    rows = editor.evaluate("window.mmsEditor.player.rows")
    editor.evaluate(f"window.mmsEditor.player.seek({(rows[-1]['start'] + rows[-1]['end']) / 2})")
    editor.wait_for_function("window.mmsEditor.player.handPaths.shownRow !== null")


def test_a_slider_edit_patches_the_table_and_draws_its_new_paths_in_one_frame(editor):
    load(editor, TWO_ROWS)
    editor.click("[data-tab=table]")
    editor.click('.mms-table tbody tr[data-row="2"] td.rownum')
    editor.click("[data-side=tuning]")
    editor.click("label:has(#paths)")
    editor.wait_for_function("window.mmsEditor.player.handPaths.paths.size > 0")
    rows = editor.evaluate("window.mmsEditor.player.rows")
    editor.evaluate("(t) => { window.mmsEditor.player.pause(); window.mmsEditor.player.seek(t); }",
                    (rows[1]["start"] + rows[1]["end"]) / 2)
    top = "(a) => Math.max(...Array.from(a).filter((_, i) => i % 3 === 1))"  # a path's highest point
    move = """(v) => new Promise((resolve) => {
      const p = window.mmsEditor.player;
      const top = TOP;
      // the paths the player holds when the new animation loads: what the frame drawn then shows
      const onLoad = () => {
        p.removeEventListener('load', onLoad);
        resolve(top(p.handPaths.paths.get(2).dom.after));
      };
      p.addEventListener('load', onLoad);
      const s = document.querySelector('input[type=range][data-column="domhandrelocy"]');
      s.value = String(v);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    })""".replace("TOP", top)
    first = editor.evaluate(move, 10)  # the group's columns are new: the table is rebuilt
    cell = '.mms-table tbody tr[data-row="2"] td[data-col="domhandrelocy"] input'
    editor.evaluate("(sel) => { document.querySelector(sel).dataset.tag = 'kept'; }", cell)
    drawn = editor.evaluate(move, 20)
    held = editor.evaluate(f"({top})(window.mmsEditor.player.handPaths.paths.get(2).dom.after)")
    assert drawn == held and drawn > first + 0.05  # the edit's own frame showed its paths (10 cm up)
    # the same input, patched to the document's value (not a rebuilt table)
    got = editor.evaluate("(sel) => ((el) => [el.dataset.tag, el.value])(document.querySelector(sel))", cell)
    assert got == ["kept", editor.evaluate("window.mmsEditor.doc.get(1, 'domhandrelocy')")]


def test_share_link_round_trip_and_embed_code(editor, browser, live_server, other_origin):  # noqa: F811
    text = "maingloss,duration,transition\nINDEX,100%,0.3\nNICHT,1.2,0.4\n\"fa:A-B\",100%,0.3\n"
    load(editor, text)
    editor.click("#share")
    link = editor.locator("#share-link").input_value()
    embed = editor.locator("#share-embed").input_value()
    assert "#mms=" in link and editor.evaluate("location.hash").startswith("#mms=")
    page, errors = open_editor(browser, live_server, url=link[len(live_server):])
    page.wait_for_function("window.mmsEditor.state.realized >= 1", timeout=60_000)
    assert page.evaluate("window.mmsEditor.doc.text") == text
    rows = page.evaluate("window.mmsEditor.player.rows")
    assert sorted({r["row"] for r in rows}) == [1, 2, 3]  # fa:A-B plays as its parts (part_of 3)
    assert [r["gloss"] for r in rows[:2]] == ["INDEX", "NICHT"]
    page.close()
    assert not errors
    # The embed code plays the same MMS on a page of another origin.
    base, folder = other_origin
    page_html = f"<!doctype html><html lang=en><body>{embed}</body></html>"
    (folder / "shared.html").write_text(page_html, encoding="utf-8")
    other = browser.new_page()
    other.goto(f"{base}/shared.html")
    other.wait_for_function("document.querySelector('mms-player').duration > 1", timeout=60_000)
    glosses = other.evaluate("document.querySelector('mms-player').glosses.map((g) => g.gloss)")
    assert glosses[:2] == ["INDEX", "NICHT"] and len(glosses) >= 3
    other.close()


def test_dictionary_search_matches_descriptions(editor):
    editor.wait_for_function("document.querySelectorAll('.dict-item').length > 10")
    editor.fill(".dict-search", "circle about l, small repeated")
    glosses = editor.locator(".dict-item").evaluate_all("(items) => items.map((i) => i.dataset.gloss)")
    assert "BAHN" in glosses
    editor.fill(".dict-search", "NICHT")
    first = editor.locator(".dict-item").first.get_attribute("data-gloss")
    assert first.startswith("NICHT")  # gloss hits first


def test_wide_table_keeps_the_gloss_column_in_view(editor):
    load(editor, example("all-columns.mms.csv"))
    editor.click("[data-tab=table]")
    assert editor.locator(".mms-table thead th").count() >= 31
    view = editor.locator("#table-view")
    gloss = editor.locator('.mms-table tbody tr[data-row="1"] td[data-col="maingloss"]')
    before = gloss.bounding_box()["x"]
    view.evaluate("(v) => { v.scrollLeft = v.scrollWidth; }")
    assert editor.evaluate("document.getElementById('table-view').scrollLeft") > 300
    after = gloss.bounding_box()["x"]
    left = view.bounding_box()["x"]
    assert after == pytest.approx(before, abs=1) and left <= after < left + 60
    head = editor.locator('.mms-table thead th[data-col="maingloss"]').bounding_box()["x"]
    assert head == pytest.approx(after, abs=1)


def test_timeline_is_a_keyboard_slider_and_tabs_are_aria_tabs(editor):
    load(editor, TWO_ROWS)
    editor.evaluate("window.mmsEditor.player.pause(); window.mmsEditor.player.seek(0.5)")
    track = editor.locator(".tl-track[role=slider]")
    assert float(track.get_attribute("aria-valuemax")) > 1
    assert track.get_attribute("aria-valuenow") == "0.50"
    track.focus()
    editor.keyboard.press("PageUp")
    assert track.get_attribute("aria-valuenow") == "1.50"
    editor.keyboard.press("ArrowLeft")
    assert float(track.get_attribute("aria-valuenow")) == pytest.approx(1.5 - 1 / 60, abs=0.006)
    editor.keyboard.press("Home")
    assert track.get_attribute("aria-valuenow") == "0.00"
    # Tabs: aria-selected follows, arrows move between tabs, each controls its panel.
    table_tab = editor.locator("#tab-table")
    assert table_tab.get_attribute("aria-selected") == "true"
    table_tab.focus()
    editor.keyboard.press("ArrowRight")
    assert editor.get_attribute("#tab-text", "aria-selected") == "true"
    assert editor.locator("#text-view").is_visible() and not editor.locator("#table-view").is_visible()
    assert editor.evaluate("document.activeElement.id") == "tab-text"
    assert editor.locator("h1").count() == 1
    assert editor.get_attribute("canvas", "aria-label")


def run_axe(page, context: object = None) -> list[dict]:
    page.add_script_tag(path=str(AXE))
    return page.evaluate("""async ([ctx, tags]) => {
      const r = await axe.run(ctx || document, {runOnly: {type: 'tag', values: tags}});
      return r.violations.map((v) => ({id: v.id, impact: v.impact,
        nodes: v.nodes.map((n) => n.target.join(' '))}));
    }""", [context, WCAG_A_AA])


def test_axe_finds_no_wcag_a_aa_violation_in_the_editor(editor):
    load(editor, example("SimultaneousGlosses.mms.csv"))
    assert run_axe(editor) == []
    # With errors listed, the CSV tab, the inflections tab and the share dialog open.
    checks = editor.evaluate("window.mmsEditor.state.checks")
    editor.evaluate("(t) => window.mmsEditor.setText(t)", TWO_ROWS.replace("NICHT,100%", "NOSUCH,-4"))
    wait_checked(editor, checks + 1)
    editor.click("[data-tab=text]")
    editor.click("[data-side=tuning]")
    assert run_axe(editor) == []
    editor.evaluate("(t) => window.mmsEditor.setText(t)", TWO_ROWS)
    editor.wait_for_function("window.mmsEditor.state.valid")
    editor.click("#share")
    editor.locator("dialog.share-dialog").wait_for()
    assert run_axe(editor) == []


def test_axe_finds_no_wcag_a_aa_violation_on_a_page_with_the_widget(browser, live_server, other_origin):  # noqa: F811
    base, folder = other_origin
    mms = TWO_ROWS.strip().replace("\n", "&#10;")
    (folder / "a11y.html").write_text(
        "<!doctype html><html lang=en><head><title>A page with a signing avatar</title></head><body><main>"
        f"<h1>Signed</h1><mms-player controls mms=\"{mms}\" style=\"width:320px;height:400px\"></mms-player>"
        f"</main><script type=module>import '{live_server}/mms-player.js';</script></body></html>",
        encoding="utf-8")
    page = browser.new_page()
    page.goto(f"{base}/a11y.html")
    page.wait_for_function("document.querySelector('mms-player').duration > 1", timeout=60_000)
    violations = run_axe(page)
    page.close()
    assert violations == []
