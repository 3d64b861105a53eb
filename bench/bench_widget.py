"""A page with one <mms-player> (issue 15), in headless Chromium against the real server:

- bytes on the wire: every response of the page (the page, the widget bundle, the avatar, the
  animation GLB), as Chromium counts them (encoded: after brotli/gzip), and without compression;
- time to first frame at 10 Mbit/s (Chromium's network throttling, 20 ms latency): from navigation
  to `ready`, which the widget fires once it has issued the first frame's draws, and to the frame's
  pixels (a 1-pixel readback in the `ready` handler waits for the GPU process; the pixel must be the
  avatar's, not the background's); server caches warm; the same page without throttling, to separate
  the network from the CPU and (software) GPU work; where the time goes (the player's marks);
- real-time ratio: media time / wall time while playing, with every frame made slow (a 60 ms task in
  each animation frame, on top of software WebGL), at 1280x800.

    .venv/bin/python bench/bench_widget.py          (prints the figures; rewrites its section of docs/web.md)
"""

from __future__ import annotations

import html
import os
import platform
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from bench.docs_section import write_section  # noqa: E402
from bench.serve import serve  # noqa: E402

SECTION = "## Figures (bench/bench_widget.py)"
MMS = (ROOT / "web" / "public" / "examples" / "role-shift.mms.csv").read_text(encoding="utf-8")
MBIT = 10
RUNS = 5

PAGE = """<!doctype html><html><head><meta charset="utf-8"><title>one widget</title></head><body>
<mms-player id="w" controls mms="{mms}" style="width:{w}px;height:{h}px"></mms-player>
<script type="module">
  window.readyAt = null;
  const w = document.getElementById('w');
  w.addEventListener('ready', () => {{
    window.readyAt = performance.now();
    const gl = w._player.renderer.getContext();  // the frame's pixels: a readback waits for them
    const px = new Uint8Array(4);
    const [x, y] = [gl.drawingBufferWidth >> 1, gl.drawingBufferHeight >> 1];
    gl.readPixels(x, y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    window.drawnAt = performance.now();
    window.centre = [...px];
  }});
  import('{server}/mms-player.js');
</script></body></html>"""

# Each animation frame carries a 60 ms task (a slow machine): the clock must still be real time.
REALTIME_JS = """async (seconds) => {
  const w = document.getElementById('w');
  let slow = true;
  const burn = () => {
    const t = performance.now();
    while (performance.now() - t < 60) { /* a slow frame */ }
    if (slow) requestAnimationFrame(burn);
  };
  requestAnimationFrame(burn);
  w.loop = true;
  // media time and wall time at each drawn frame (media time unwrapped across loops)
  const samples = [];
  let wraps = 0, last = -1;
  w._player.addEventListener('frame', () => {
    if (w.paused) return;
    const t = w.currentTime;
    if (t < last) wraps++;
    last = t;
    samples.push([performance.now(), t + wraps * w.duration]);
  });
  await w.play();
  await new Promise((r) => setTimeout(r, seconds * 1000));
  slow = false;
  w.pause();
  const [a, b] = [samples[1], samples[samples.length - 1]]; // [0]: drawn by play() itself
  const wall = (b[0] - a[0]) / 1000;
  return { ratio: (b[1] - a[1]) / wall, fps: (samples.length - 2) / wall, wall };
}"""


def load_page(browser, url: str, *, mbit: float | None, compressed: bool = True) -> dict:
    """Loads the page in a fresh context (no HTTP cache): bytes per response and ms to `ready`."""
    context = browser.new_context(viewport={"width": 1280, "height": 800},
                                  extra_http_headers=None if compressed else {"Accept-Encoding": "identity"})
    page = context.new_page()
    cdp = context.new_cdp_session(page)
    cdp.send("Network.enable")
    cdp.send("Network.setCacheDisabled", {"cacheDisabled": True})
    if mbit:
        cdp.send("Network.emulateNetworkConditions", {"offline": False, "latency": 20,
                                                       "downloadThroughput": mbit * 1e6 / 8,
                                                       "uploadThroughput": mbit * 1e6 / 8})
    urls: dict[str, str] = {}
    sizes: dict[str, int] = {}
    cdp.on("Network.responseReceived", lambda e: urls.__setitem__(e["requestId"], e["response"]["url"]))
    cdp.on("Network.loadingFinished",
           lambda e: sizes.__setitem__(e["requestId"], int(e["encodedDataLength"])))
    page.goto(url)
    page.wait_for_function("window.readyAt !== null", timeout=120_000)
    ready_ms, drawn_ms, centre = page.evaluate("[window.readyAt, window.drawnAt, window.centre]")
    if sum(centre[:3]) > 300:  # the background is light grey, the avatar's suit dark blue
        raise SystemExit(f"the first frame's centre pixel is {centre}: not the avatar")
    arrived = page.evaluate("""() => Object.fromEntries(performance.getEntriesByType('resource')
        .map((e) => [e.name.split('?')[0].split('/').pop(), Math.round(e.responseEnd)]))""")
    marks = page.evaluate("""() => Object.fromEntries(performance.getEntriesByType('mark')
        .filter((m) => m.name.startsWith('mms-player:'))
        .map((m) => [m.name.slice(11), Math.round(m.startTime)]))""")
    page.wait_for_timeout(300)
    context.close()
    per = {}
    for rid, n in sizes.items():
        name = urls.get(rid, "?").split("?")[0].rsplit("/", 1)[-1] or "page"
        per[name] = per.get(name, 0) + n
    per = {k: v for k, v in per.items() if v}
    return {"ready_ms": ready_ms, "drawn_ms": drawn_ms, "bytes": sum(per.values()), "per": per,
            "arrived": arrived, "marks": marks}


def main() -> None:
    from conftest import serve_folder
    from playwright.sync_api import sync_playwright
    from test_web_support import build_web

    from server import create_app
    from server.browser import launch_chromium

    build_web()
    app = create_app({"web_dist": str(ROOT / "web" / "dist")})
    httpd, server = serve(app)
    import tempfile

    with tempfile.TemporaryDirectory() as folder, serve_folder(folder) as other:
        for name, (w, h) in {"one.html": (360, 480), "wide.html": (1280, 800)}.items():
            text = PAGE.format(mms=html.escape(MMS, quote=True), server=server, w=w, h=h)
            Path(folder, name).write_text(text, encoding="utf-8")
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            load_page(browser, f"{other}/one.html", mbit=None)  # warms the server's caches
            plain = load_page(browser, f"{other}/one.html", mbit=None, compressed=False)
            runs = [load_page(browser, f"{other}/one.html", mbit=MBIT) for _ in range(RUNS)]
            fast = [load_page(browser, f"{other}/one.html", mbit=None) for _ in range(RUNS)]
            page = browser.new_page(viewport={"width": 1300, "height": 820})
            page.goto(f"{other}/wide.html")
            page.wait_for_function("window.readyAt !== null", timeout=120_000)
            rt = page.evaluate(REALTIME_JS, 8)
            page.close()
            browser.close()
    httpd.shutdown()

    wire = runs[0]
    med = statistics.median
    typical = sorted(runs, key=lambda r: r["drawn_ms"])[len(runs) // 2]  # the median run's breakdown
    lines = [
        f"Machine: {os.cpu_count()} cores, {platform.machine()}, headless Chromium with software WebGL "
        "(SwiftShader), one page with one widget (`role-shift.mms.csv`, 360x480).",
        "",
        "| figure | value |",
        "| --- | --- |",
        f"| bytes on the wire, compressed (brotli) | {wire['bytes']:,} B |",
    ]
    for name, n in sorted(wire["per"].items(), key=lambda kv: -kv[1]):
        lines.append(f"| &nbsp;&nbsp;{name} | {n:,} B |")
    lines += [
        f"| bytes on the wire, no compression (`Accept-Encoding: identity`) | {plain['bytes']:,} B |",
        f"| time to first frame at {MBIT} Mbit/s, pixels drawn (median of {RUNS}, cold browser cache) | "
        f"{med(r['drawn_ms'] for r in runs):.0f} ms (best {min(r['drawn_ms'] for r in runs):.0f}) |",
        f"| &nbsp;&nbsp;`ready` fired (first frame's draws issued) | "
        f"{med(r['ready_ms'] for r in runs):.0f} ms |",
        "| &nbsp;&nbsp;downloads done at (ms after navigation, median run) | "
        + ", ".join(f"{k} {v}" for k, v in sorted(typical["arrived"].items(), key=lambda kv: kv[1])) + " |",
        "| &nbsp;&nbsp;the player's steps (ms after navigation, median run) | "
        + ", ".join(f"{k} {v}" for k, v in sorted(typical["marks"].items(), key=lambda kv: kv[1]))
        + f", ready {typical['ready_ms']:.0f}, pixels {typical['drawn_ms']:.0f} |",
        f"| the same page without throttling, pixels drawn (median of {RUNS}) | "
        f"{med(r['drawn_ms'] for r in fast):.0f} ms (`ready` {med(r['ready_ms'] for r in fast):.0f} ms) |",
        f"| real-time ratio, media / wall time, 60 ms extra per frame, 1280x800 | {rt['ratio']:.3f} "
        f"({rt['fps']:.1f} frames/s drawn over {rt['wall']:.1f} s) |",
    ]
    lines += [
        "",
        "The first frame needs the downloads and then the avatar's shader programs, and the pipelines",
        "software WebGL (SwiftShader, on the CPU) builds at a program's first draw: about 150-250 ms each",
        "on these cores, most of the time to first frame when done after the downloads. So: the avatar and",
        "realize requests go out before the WebGL context is made; the avatar GLB's JSON chunk comes first,",
        "and a stand-in made from it alone (the same materials and vertex formats, three zero vertices per",
        "primitive; `web/src/player/warmup.js`) is drawn while the mesh data still downloads, so the avatar",
        "finds its programs and pipelines made (step `warm-up-drawn`, before `avatar-parsed` unless other",
        "work holds the CPU; the first frame links no program, `tests/test_web_first_frame.py`); avatar",
        "parts drawn alike share programs",
        "(`web/src/player/programs.js`: a white texture and white vertex colours, no pixel changes; 5",
        "programs instead of 7). Nothing is drawn before the warm-up (the canvas shows the backdrop in",
        "CSS until then; a frame of the empty stage made its programs at once, holding the page's script",
        "while the avatar's first bytes waited) and the widget draws one frame on `ready`, not two. The",
        "loading spinner turns in 8 steps over 2.4 s: in headless Chromium every frame the compositor",
        "makes holds the GPU process's main thread for 70-95 ms (software), and at a step every 0.11 s",
        "the program links and the warm-up's frame waited behind them (first frame 1989 -> 1469 ms, one",
        "A/B run).",
        "No vertex is skinned in script for the avatar's bounds (three.js sorts by a skinned mesh's",
        "bounding sphere and made one by skinning every vertex; the camera framing measured the same way:",
        "~250 ms together here); the bind pose's bounds serve. Where the CPU draws WebGL, the page's one",
        "context is made without multisampling (`web/src/player/gpu.js`; ~130 ms per context made).",
        "Left after the downloads: decoding the avatar, the first frame's morph-target textures (built on",
        "the CPU) and its draw in software. The unthrottled row is the same work without the network: on",
        "this machine the CPU and software-GPU part, not the bytes, bounds the time to first frame.",
        "Identical realize requests get the server's kept answer (`server/answers.py`).",
        "The real-time ratio is measured at the drawn frames (media time unwrapped across loops).",
    ]
    text = "\n".join(lines)
    print(text)
    write_section(ROOT / "docs" / "web.md", SECTION, text)

if __name__ == "__main__":
    main()
