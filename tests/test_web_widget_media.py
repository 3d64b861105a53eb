"""<mms-player> as frameworks and media code use it (issue 15): createElement, properties before
insertion, play() as a Promise, currentTime before `ready`, `ready` once, the playbackRate rule,
captions (the user's glosses, can be turned off), the server's hint in the error overlay, and the
loading state on a slow link. Real server, real Chromium (software WebGL)."""

from __future__ import annotations

import json

import pytest
from test_web_support import TWO_READY, live_server, other_origin, page_on, web_build  # noqa: F401  (fixtures)
from test_web_support import widget_events as events

pytestmark = pytest.mark.e2e

MMS = "maingloss,duration,transition\ngest:PAUSENPOSITION,0.3,0.2\nnum:5,0.4,0.2\nINDEX,0.4,0.2\n"

# No element in the HTML: the page makes them as React, Vue or Lit do, one before the element is even
# defined (its properties then sit on the instance until the class upgrades it).
PAGE = """<!doctype html><html><head><meta charset="utf-8"><title>framework</title></head>
<body style="margin:0">
<div id="app"></div>
<script type="module">
  const mms = {mms};
  window.events = [];
  const listen = (el, id) => {{
    for (const type of ['ready', 'play', 'pause', 'ended', 'glossstart', 'glossend', 'error']) {{
      el.addEventListener(type, (e) => window.events.push({{ id, type, detail: e.detail }}));
    }}
  }};
  // 1. made before the class is defined, properties set, inserted; upgraded when the module loads
  const early = document.createElement('mms-player');
  early.id = 'early';
  early.mms = mms;
  early.style.cssText = 'display:block;width:240px;height:300px';
  listen(early, 'early');
  document.getElementById('app').append(early);
  await import('{server}/mms-player.js');
  // 2. made by createElement after definition: no attributes from the constructor
  const el = document.createElement('mms-player');
  window.bareAttributes = el.getAttributeNames();
  el.id = 'fw';
  el.style.cssText = 'display:block;width:240px;height:300px';
  el.mms = mms;
  el.currentTime = 0.6;          // before `ready`: kept
  el.playbackRate = 2;
  listen(el, 'fw');
  document.getElementById('app').append(el);
  window.connectedAttributes = el.getAttributeNames();
  window.fw = el;
  window.early = early;
</script></body></html>"""


@pytest.fixture
def page(browser, live_server, other_origin):  # noqa: F811
    base, folder = other_origin
    text = PAGE.format(server=live_server, mms=json.dumps(MMS))
    (folder / "framework.html").write_text(text, encoding="utf-8")
    with page_on(browser, f"{base}/framework.html", (600, 700), TWO_READY) as p:
        yield p


def test_created_elements_play_and_fire_events(page):
    assert page.evaluate("window.bareAttributes") == []
    attrs = page.evaluate("window.connectedAttributes")
    assert "tabindex" in attrs and "role" in attrs
    assert page.evaluate("window.fw.shadowRoot.querySelectorAll('canvas').length") == 1
    # the element made before its class existed kept what was set on it
    glosses = [g["gloss"] for g in page.evaluate("window.early.glosses")]
    assert glosses == ["gest:PAUSENPOSITION", "num:5", "INDEX"]
    assert page.evaluate("window.early.playbackRate") == 1
    assert page.evaluate("window.fw.playbackRate") == 2
    page.evaluate("window.early.currentTime = 0; window.early.play()")
    page.wait_for_function("window.events.some((e) => e.id === 'early' && e.type === 'ended')",
                           timeout=30_000)
    assert [e["detail"]["row"] for e in events(page, "early", "glossstart")] == [1, 2, 3]
    assert [e["type"] for e in page.evaluate("window.events.filter((e) => e.id === 'early')")
            if e["type"] in ("play", "pause", "ended")] == ["play", "pause", "ended"]


def test_currenttime_set_before_ready_is_kept_and_ready_fires_once(page):
    assert page.evaluate("window.fw.currentTime") == pytest.approx(0.6, abs=1e-6)
    assert page.evaluate("window.fw.paused") is True
    assert page.evaluate("window.fw.readyState") == 4
    # moved elsewhere in the page (as frameworks do when they reorder): no second `ready`
    page.evaluate("document.body.append(window.fw)")
    page.wait_for_function("window.fw.readyState === 4")
    page.wait_for_timeout(300)
    assert len(events(page, "fw", "ready")) == 1
    assert page.evaluate("window.fw.currentTime") == pytest.approx(0.6, abs=1e-6)


def test_play_returns_a_promise_like_a_media_element(page):
    # resolves once playing
    state = page.evaluate("""async () => { const p = window.fw.play(); const isPromise = p instanceof Promise;
        await p; return { isPromise, paused: window.fw.paused }; }""")
    assert state == {"isPromise": True, "paused": False}
    page.evaluate("window.fw.pause()")
    # play() before the animation is there: resolves when it plays; pause() first: AbortError
    state = page.evaluate("""async (mms) => {
        const el = document.createElement('mms-player');
        el.style.cssText = 'display:block;width:160px;height:200px';
        el.mms = mms;
        document.body.append(el);
        const first = el.play();
        const early = el.paused;
        await first;
        const playing = !el.paused;
        el.pause();
        const other = document.createElement('mms-player');
        other.mms = mms;
        document.body.append(other);
        const aborted = other.play().then(() => 'resolved', (e) => e.name);
        other.pause();
        return { early, playing, aborted: await aborted }; }""", MMS)
    assert state == {"early": False, "playing": True, "aborted": "AbortError"}
    # an MMS the server rejects: the promise rejects with NotSupportedError
    name = page.evaluate("""async () => { const el = document.createElement('mms-player');
        el.mms = 'maingloss,duration\\nINDEX,-1\\n'; document.body.append(el);
        return el.play().then(() => 'resolved', (e) => e.name); }""")
    assert name == "NotSupportedError"


def test_playbackrate_outside_the_range_is_rejected(page):
    out = page.evaluate("""() => { const el = window.fw; const seen = {};
        try { el.playbackRate = 10; seen.ten = 'accepted'; } catch (e) { seen.ten = e.name; }
        try { el.playbackRate = NaN; seen.nan = 'accepted'; } catch (e) { seen.nan = e.name; }
        seen.after = el.playbackRate;
        el.setAttribute('speed', '10');  // an attribute cannot throw: clamped, and the clamp shows
        seen.attribute = el.playbackRate;
        seen.player = el._player.playbackRate;
        seen.range = [el.constructor.MIN_PLAYBACK_RATE, el.constructor.MAX_PLAYBACK_RATE];
        return seen; }""")
    assert out == {"ten": "NotSupportedError", "nan": "TypeError", "after": 2, "attribute": 2, "player": 2,
                   "range": [0.25, 2]}


def test_caption_shows_the_users_glosses_and_can_be_turned_off(page):
    rows = page.evaluate("window.fw.glosses")
    caption = """(t) => { window.fw.currentTime = t;
        const c = window.fw.shadowRoot.querySelector('.mmsp-caption');
        if (c.hidden || getComputedStyle(c).display === 'none') return null;
        return [...c.querySelectorAll('.mmsp-gloss')].map((g) => g.textContent); }"""
    mid = {r["gloss"]: (r["start"] + r["end"]) / 2 for r in rows}
    assert page.evaluate(caption, mid["gest:PAUSENPOSITION"]) in (None, ["5"])  # a gesture is no word
    assert "5" in page.evaluate(caption, mid["num:5"])  # without its dictionary class
    shown = page.evaluate(caption, mid["INDEX"])
    assert "INDEX" in shown and not any(":" in g for g in shown)
    page.evaluate("window.fw.captions = false")
    assert page.evaluate("window.fw.hasAttribute('nocaption')")
    assert page.evaluate(caption, mid["INDEX"]) is None
    page.evaluate("window.fw.removeAttribute('nocaption')")
    assert "INDEX" in page.evaluate(caption, mid["INDEX"] + 0.01)


def test_error_overlay_shows_the_servers_hint(page):
    page.evaluate("window.fw.mms = 'maingloss,duration\\nINDX,0.5\\n'")
    page.wait_for_function("window.events.some((e) => e.id === 'fw' && e.type === 'error')", timeout=30_000)
    err = events(page, "fw", "error")[0]["detail"]["errors"][0]
    assert err["hint"]
    shown = page.evaluate("window.fw.shadowRoot.querySelector('.error').innerText")
    assert f"row {err['row']}" in shown and err["message"] in shown and err["hint"] in shown


LOADING_PAGE = """<!doctype html><html><body>
<mms-player id="w" mms="{mms}" style="display:block;width:240px;height:300px"></mms-player>
<script type="module">
  import '{server}/mms-player.js';
  const w = document.getElementById('w');
  window.seen = [];
  const look = () => {{ const box = w.shadowRoot && w.shadowRoot.querySelector('.loading');
    const shown = !!box && !box.hidden && getComputedStyle(box).display !== 'none';
    window.seen.push({{ t: performance.now(), shown,
                       busy: w.getAttribute('aria-busy'), ready: w.readyState }});
    if (w.readyState !== 4 || window.seen.length < 5) requestAnimationFrame(look); }};
  look();
</script></body></html>"""


def test_loading_state_shows_on_a_slow_link(browser, live_server, other_origin):  # noqa: F811
    import html

    base, folder = other_origin
    (folder / "loading.html").write_text(
        LOADING_PAGE.format(server=live_server, mms=html.escape(MMS, quote=True)), encoding="utf-8")
    context = browser.new_context()
    page = context.new_page()
    cdp = context.new_cdp_session(page)
    cdp.send("Network.enable")
    cdp.send("Network.emulateNetworkConditions",
             {"offline": False, "latency": 40, "downloadThroughput": 10e6 / 8, "uploadThroughput": 5e6 / 8})
    page.goto(f"{base}/loading.html")
    page.wait_for_function("document.getElementById('w').readyState === 4", timeout=60_000)
    page.wait_for_timeout(200)
    seen = page.evaluate("window.seen")
    waiting = [s for s in seen if s["ready"] != 4]
    # the spinner, while it loads
    assert waiting and all(s["shown"] and s["busy"] == "true" for s in waiting[1:])
    assert waiting[-1]["t"] - waiting[0]["t"] > 100  # it was there for a while on this link
    last = page.evaluate("""() => { const w = document.getElementById('w');
        const box = w.shadowRoot.querySelector('.loading');
        return { hidden: box.hidden, busy: w.getAttribute('aria-busy') }; }""")
    assert last == {"hidden": True, "busy": "false"}
    context.close()
