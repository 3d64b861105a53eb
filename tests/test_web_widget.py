"""<mms-player> embedded in a page of another origin, and the render page of the video export."""

from __future__ import annotations

import numpy as np
import pytest
from test_web_support import TWO_READY, example, grab, live_server, other_origin, page_on, web_build  # noqa: F401  (fixtures)
from test_web_support import widget_events as events

from converter.realize import LEAD_OUT

pytestmark = pytest.mark.e2e

MMS_A = "maingloss,duration,transition\nINDEX,0.4,0.2\nNICHT,0.5,0.3\nINDEX,0.4,0.3\n"

PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>embed</title></head>
<body style="margin:0;background:#fff">
<mms-player id="a" src="a.mms.csv" controls speed="2" style="width:300px;height:380px"></mms-player>
<mms-player id="b" server="{server}" style="width:300px;height:380px"></mms-player>
<script type="module">
  import '{server}/mms-player.js';
  window.events = [];
  for (const id of ['a', 'b']) {{
    const el = document.getElementById(id);
    for (const type of ['ready', 'play', 'pause', 'ended', 'glossstart', 'glossend', 'error']) {{
      el.addEventListener(type, (e) => window.events.push({{id, type, detail: e.detail}}));
    }}
  }}
  document.getElementById('b').setAttribute('mms', {mms_b});
</script>
</body></html>
"""


@pytest.fixture
def embed(browser, live_server, other_origin):  # noqa: F811
    import json

    base, folder = other_origin
    (folder / "a.mms.csv").write_text(MMS_A, encoding="utf-8")
    mms_b = json.dumps(example("HandRot-INDEX-X5.mms.csv"))
    (folder / "embed.html").write_text(PAGE.format(server=live_server, mms_b=mms_b), encoding="utf-8")
    with page_on(browser, f"{base}/embed.html", (700, 420), TWO_READY, timeout=30_000) as page:
        yield page


def test_two_widgets_on_another_origin_play_and_report_glosses(embed, live_server):  # noqa: F811
    assert embed.evaluate("location.origin") != live_server
    glosses = embed.evaluate("document.getElementById('a').glosses")
    assert [g["gloss"] for g in glosses] == ["INDEX", "NICHT", "INDEX"]
    duration = embed.evaluate("document.getElementById('a').duration")
    assert duration == pytest.approx(max(g["end"] for g in glosses) + LEAD_OUT, abs=0.05)  # then back to rest
    assert embed.evaluate("document.getElementById('a').playbackRate") == 2
    embed.evaluate("document.getElementById('a').play()")
    embed.wait_for_function("window.events.some((e) => e.id === 'a' && e.type === 'ended')", timeout=30_000)
    starts = [e["detail"] for e in events(embed, "a", "glossstart")]
    assert [s["row"] for s in starts] == [1, 2, 3]
    assert [s["gloss"] for s in starts] == ["INDEX", "NICHT", "INDEX"]
    assert [e["detail"]["row"] for e in events(embed, "a", "glossend")] == [1, 2, 3]
    assert embed.evaluate("document.getElementById('a').paused")
    # The other widget has its own canvas and was not started.
    assert embed.evaluate("document.getElementById('b').paused")
    assert embed.evaluate("document.getElementById('b').duration") > 1
    assert not events(embed, "b", "glossstart")
    canvases = embed.evaluate("[...document.querySelectorAll('mms-player')]"
                              ".map((e) => e.shadowRoot.querySelectorAll('canvas').length)")
    assert canvases == [1, 1]
    avatar_fetches = embed.evaluate("performance.getEntriesByType('resource')"
                                    ".filter((e) => e.name.endsWith('/assets/avatar.glb')).length")
    assert avatar_fetches == 1


def test_widget_survives_reinsertion_and_space_toggles(embed):
    b = "document.getElementById('b')"
    embed.evaluate(f"{b}.currentTime = 0.7")
    embed.evaluate(f"window.kept = {b}; {b}.remove()")
    assert embed.evaluate("window.kept.shadowRoot.querySelectorAll('canvas').length") == 0
    embed.evaluate("document.body.appendChild(window.kept)")
    # Issue 15: `ready` fires once per source, as a media element's; re-inserted, the element can
    # play again (readyState 4) without announcing it twice.
    embed.wait_for_function("window.kept.readyState === 4")
    assert len(events(embed, "b", "ready")) == 1
    assert embed.evaluate("window.kept.shadowRoot.querySelectorAll('canvas').length") == 1
    assert embed.evaluate("window.kept.currentTime") == pytest.approx(0.7, abs=1e-6)
    frame = grab(embed, 0.7, "window.kept._player")
    assert frame.std() > 5  # the avatar is drawn again
    embed.focus("#b")
    embed.keyboard.press("Space")
    assert embed.evaluate("window.kept.paused") is False
    embed.keyboard.press("Space")
    assert embed.evaluate("window.kept.paused") is True


# Counts the page's requestAnimationFrame calls from now on (the player calls the global each frame).
COUNT_FRAMES_JS = """() => {
  window.rafCalls = 0;
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => { window.rafCalls++; return raf(cb); };
}"""


def frames_asked(page, ms: int) -> int:
    page.evaluate("window.rafCalls = 0")
    page.wait_for_timeout(ms)
    return page.evaluate("window.rafCalls")


RENDERER_JS = """() => { const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return gl.getParameter(info.UNMASKED_RENDERER_WEBGL); }"""


def test_live_players_skip_multisampling_where_the_cpu_draws(embed):
    # Here WebGL is SwiftShader (software): multisampling would cost ~28 % of every frame.
    assert "SwiftShader" in embed.evaluate(RENDERER_JS)
    attrs = embed.evaluate("[...document.querySelectorAll('mms-player')].map((e) => "
                           "e._player.renderer.getContext().getContextAttributes().antialias)")
    assert attrs == [False, False]


def test_paused_widgets_ask_for_no_frames(embed):
    # A paused player draws only when something in view changes: a rAF loop kept running while paused
    # cost ~13 % of a core per page in software WebGL, taken from the page and the server beside it.
    a = "document.getElementById('a')"
    embed.evaluate(COUNT_FRAMES_JS)
    embed.wait_for_timeout(300)  # a frame already asked for may still come
    assert frames_asked(embed, 1000) == 0
    embed.evaluate(f"{a}.play()")
    assert frames_asked(embed, 600) >= 3  # playing: a frame at every vsync the page gets
    embed.evaluate(f"{a}.pause()")
    embed.wait_for_timeout(300)
    assert frames_asked(embed, 1000) == 0
    # A change of view while paused is drawn (once), then the loop rests again.
    embed.evaluate(f"window.drawn = 0; {a}._player.addEventListener('frame', () => window.drawn++);"
                   f"{a}.setAttribute('camera', 'hands')")
    embed.wait_for_function("window.drawn >= 1")
    embed.wait_for_timeout(300)
    assert frames_asked(embed, 1000) == 0


def test_widget_reports_server_errors(embed):
    embed.evaluate("document.getElementById('a').setAttribute('mms', 'maingloss,duration\\nINDEX,-1\\n')")
    embed.wait_for_function("window.events.some((e) => e.id === 'a' && e.type === 'error')")
    err = events(embed, "a", "error")[0]["detail"]["errors"][0]
    assert err["row"] == 1 and err["message"]


def test_render_page_contract(browser, live_server):  # noqa: F811
    page = browser.new_page(viewport={"width": 400, "height": 400})
    page.goto(f"{live_server}/render.html")
    page.wait_for_function("window.mmsRender && true")
    page.evaluate("window.mmsRender.ready")
    # The page plays an animation GLB the server made (as video export hands it the job's GLB).
    info = page.evaluate("""async (mms) => {
        const res = await fetch('/api/realize?format=glb', { method: 'POST', body: mms,
                                                            headers: { 'Content-Type': 'text/csv' } });
        const animation = URL.createObjectURL(await res.blob());
        return window.mmsRender.load({ animation, width: 240, height: 320, camera: 'front',
                                       subtitles: true }); }""", MMS_A)
    assert [r["gloss"] for r in info["rows"]] == ["INDEX", "NICHT", "INDEX"] and info["duration"] > 1
    grab_js = """async (t) => { await window.mmsRender.seek(t); const c = window.mmsRender.canvas;
        const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        return Array.from(px.filter((_, i) => i % 4 === 0)); }"""
    t = info["rows"][1]["start"] + 0.1
    first = np.array(page.evaluate(grab_js, t))
    page.evaluate(grab_js, 0.05)
    again = np.array(page.evaluate(grab_js, t))
    assert first.size == 240 * 320 and np.array_equal(first, again)
    # A video is multisampled even where the CPU draws WebGL (the live players there are not).
    assert page.evaluate("document.querySelector('#stage canvas').getContext('webgl2')"
                         ".getContextAttributes().antialias") is True
    page.close()


AUTOPLAY_PAGE = """<!doctype html><html><body>
<mms-player id="w" autoplay mms="{mms}" style="width:200px;height:260px"></mms-player>
<script type="module">
  import '{server}/mms-player.js';
  window.readyAt = null;
  document.getElementById('w').addEventListener('ready', () => {{ window.readyAt = performance.now(); }});
</script></body></html>"""


@pytest.mark.parametrize("reduced", [False, True])
def test_autoplay_respects_reduced_motion(browser, live_server, other_origin, reduced):  # noqa: F811
    import html

    base, folder = other_origin
    (folder / "autoplay.html").write_text(
        AUTOPLAY_PAGE.format(server=live_server, mms=html.escape(MMS_A, quote=True)), encoding="utf-8")
    context = browser.new_context(reduced_motion="reduce" if reduced else "no-preference")
    page = context.new_page()
    page.goto(f"{base}/autoplay.html")
    page.wait_for_function("window.readyAt !== null", timeout=30_000)
    page.wait_for_timeout(300)
    assert page.evaluate("document.getElementById('w').paused") is reduced
    context.close()


def test_many_widgets_stay_within_the_webgl_context_budget(browser, live_server, other_origin):  # noqa: F811
    import html

    base, folder = other_origin
    mms = html.escape(MMS_A, quote=True)
    players = "\n".join(f'<mms-player id="p{i}" mms="{mms}" style="display:block;width:160px;height:200px;'
                        f'margin-bottom:400px"></mms-player>' for i in range(12))
    (folder / "many.html").write_text(
        f"<!doctype html><html><body>{players}<script type=module>import '{live_server}/mms-player.js';"
        "window.ready = 0; document.querySelectorAll('mms-player').forEach((p) => p.addEventListener('ready',"
        " () => { window.ready++; }));</script></body></html>", encoding="utf-8")
    page = browser.new_page(viewport={"width": 400, "height": 500})
    page.goto(f"{base}/many.html")
    page.wait_for_function("window.ready === 12", timeout=60_000)
    count = ("[...document.querySelectorAll('mms-player')]"
             ".filter((p) => p.shadowRoot.querySelector('canvas')).length")
    page.wait_for_function(f"{count} <= 8")
    # Every player still answers, and one scrolled into view gets its renderer back and plays.
    assert page.evaluate("[...document.querySelectorAll('mms-player')].every((p) => p.duration > 1)")
    released = page.evaluate("[...document.querySelectorAll('mms-player')]"
                             ".find((p) => !p.shadowRoot.querySelector('canvas')).id")
    page.evaluate(f"document.getElementById('{released}').scrollIntoView()")
    page.wait_for_function(f"!!document.getElementById('{released}').shadowRoot.querySelector('canvas')")
    page.evaluate(f"document.getElementById('{released}').play()")
    page.wait_for_function(f"document.getElementById('{released}').currentTime > 0.2")
    assert page.evaluate(count) <= 9
    page.close()
