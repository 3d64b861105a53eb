"""The widget's first frame (issue 15) in real Chromium: the avatar's programs are all made by the
shader warm-up (web/src/player/warmup.js) before its mesh data is in, so the first frame links none;
avatar parts drawn alike share programs (web/src/player/programs.js) without changing a pixel; it
skins no vertex in script and makes one WebGL context; and the page draws two WebGL frames until the
user does something: the warm-up's and the first frame (software WebGL spends ~60-250 ms on each,
and one frame of the empty stage made its programs at once, holding the page's script)."""

from __future__ import annotations

import html

import pytest
from test_web_support import example, live_server, other_origin, page_on, web_build  # noqa: F401  (fixtures)

# Records every linkProgram and the player's marks; the first frame's centre pixel on `ready`.
PAGE = """<!doctype html><html><head><meta charset="utf-8"></head><body>
<mms-player id="w" mms="{mms}" style="width:360px;height:480px"></mms-player>
<script>
  window.links = [];
  window.frames = []; // three.js clears once per frame drawn
  const link = WebGL2RenderingContext.prototype.linkProgram;
  WebGL2RenderingContext.prototype.linkProgram = function (p) {{
    window.links.push(performance.now());
    return link.call(this, p);
  }};
  const clear = WebGL2RenderingContext.prototype.clear;
  WebGL2RenderingContext.prototype.clear = function (bits) {{
    window.frames.push(performance.now());
    return clear.call(this, bits);
  }};
</script>
<script type="module">
  const w = document.getElementById('w');
  w.addEventListener('ready', () => {{
    const gl = w._player.renderer.getContext();
    const px = new Uint8Array(4);
    const [x, y] = [gl.drawingBufferWidth >> 1, gl.drawingBufferHeight >> 1];
    gl.readPixels(x, y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    window.first = {{ centre: [...px], programs: w._player.renderer.info.programs.length,
      frames: window.frames.length }};
  }});
  import('{server}/mms-player.js');
</script></body></html>"""


def test_the_first_frame_links_no_program_the_warm_up_did_not(browser, live_server, other_origin):  # noqa: F811
    base, folder = other_origin
    mms = html.escape(example("role-shift.mms.csv"), quote=True)
    (folder / "first.html").write_text(PAGE.format(mms=mms, server=live_server), encoding="utf-8")
    page = browser.new_page(viewport={"width": 400, "height": 520})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    cdp = page.context.new_cdp_session(page)
    cdp.send("Network.enable")
    # the avatar's mesh data then comes well after its JSON chunk, as on a real network
    rate = 10e6 / 8
    cdp.send("Network.emulateNetworkConditions", {"offline": False, "latency": 20,
                                                   "downloadThroughput": rate, "uploadThroughput": rate})
    try:
        page.goto(f"{base}/first.html")
        page.wait_for_function("window.first !== undefined", timeout=60_000)
        first, links, marks = page.evaluate("""() => [window.first, window.links,
            Object.fromEntries(performance.getEntriesByType('mark').map((m) => [m.name, m.startTime]))]""")
        page.wait_for_timeout(600)  # a paused player draws nothing more
        frames = page.evaluate("window.frames")
    finally:
        page.close()
    assert not errors, errors
    assert sum(first["centre"][:3]) < 300, f"the first frame's centre is {first['centre']}, not the avatar"
    drawn = marks["mms-player:warm-up-drawn"]  # (before or after the mesh data is parsed: CPU load decides)
    assert links and max(links) < drawn, "the avatar's first frame linked a program the warm-up did not make"
    assert first["programs"] == len(links)
    # the warm-up's frame (once the avatar's JSON chunk is in), then the avatar's first frame on `ready`
    assert first["frames"] == 2, f"{first['frames']} frames drawn until ready"
    assert frames[0] >= marks["mms-player:avatar-document"], "a frame of the empty stage before the warm-up"
    assert len(frames) == 2, f"{len(frames) - 2} more frames drawn by the paused player"


@pytest.mark.parametrize(("morphs", "eye"), [
    ([], [0, 1.55, 0.9]),  # the face, at rest
    ([[i, 0.7] for i in range(0, 52, 3)], [0, 1.55, 0.7]),  # some blendshapes
    ([[i, 1.0] for i in range(52)], [0.3, 1.6, 0.6]),  # all of them: the mouth open, teeth and tongue seen
    ([], [0, 1.2, 3.5]),  # the whole body
])
def test_shared_programs_change_no_pixel(browser, static_server, morphs, eye):
    url = f"{static_server}/tests/pages/avatar_programs.html"
    with page_on(browser, url, (400, 520), "window.loaded") as page:
        r = page.evaluate("([m, e]) => compare(m, e)", [morphs, eye])
    assert r["avatar"] > 2000, r  # the avatar is in the picture
    assert r["after"] < r["before"], r
    assert r["differing"] == 0, r


# Every WebGL context the page makes (a canvas answers its existing context again: counted once).
COUNT_CONTEXTS_JS = """(() => {
  window.contexts = new Set();
  const get = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (type, attrs) {
    const ctx = get.call(this, type, attrs);
    if (ctx && String(type).startsWith('webgl')) window.contexts.add(ctx);
    return ctx;
  };
  window.contextCount = () => window.contexts.size;
})();"""

# three.js functions that skin vertices on the CPU (bounds of a skinned mesh).
CPU_SKINNING = {"getVertexPosition", "applyBoneTransform"}


def test_the_first_frame_skins_nothing_on_the_cpu_and_makes_one_context(browser, live_server, other_origin):  # noqa: F811
    # three.js makes a skinned mesh's bounds by skinning every vertex in script (~100 ms of the first
    # frame in software WebGL, ~150 ms more for the camera's framing), and each WebGL context costs
    # ~130 ms to make in SwiftShader: the first frame needs neither.
    base, folder = other_origin
    mms = html.escape(example("role-shift.mms.csv"), quote=True)
    (folder / "first.html").write_text(PAGE.format(mms=mms, server=live_server), encoding="utf-8")
    page = browser.new_page(viewport={"width": 400, "height": 520})
    page.add_init_script(COUNT_CONTEXTS_JS)
    cdp = page.context.new_cdp_session(page)
    cdp.send("Profiler.enable")
    cdp.send("Profiler.setSamplingInterval", {"interval": 100})
    cdp.send("Profiler.start")
    try:
        page.goto(f"{base}/first.html")
        page.wait_for_function("window.first !== undefined", timeout=60_000)
        profile = cdp.send("Profiler.stop")["profile"]
        contexts = page.evaluate("window.contextCount()")
    finally:
        page.close()
    names = {n["id"]: n["callFrame"]["functionName"] for n in profile["nodes"]}
    sampled = [names[s] for s in profile["samples"]]
    assert len(sampled) > 1000  # the profile covers the load
    skinning = [n for n in sampled if n in CPU_SKINNING]
    assert not skinning, f"{len(skinning)} samples skinning vertices on the CPU: {sorted(set(skinning))}"
    assert contexts == 1
