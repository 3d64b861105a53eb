"""What the web avatar costs to draw, before and after its draw passes, in one browser session.

The editor (1280x800, headless Chromium, software WebGL) opens the 42-row FingerAlphabet, paused in
row 2 as bench/bench_edit.py leaves it; one paused frame is drawn and read back (gl.readPixels in the
same task, median of 7, bench_edit's measure), the whole view and with the avatar hidden. The page's
`/assets/avatar.glb` is answered in turn with the web avatar before the draw passes
(`web_avatar_glb(avatar.glb, draw_passes=False)`) and with the committed one, ROUNDS times each,
interleaved, a fresh page each time; medians over the rounds. Also: bytes of each (raw, brotli), the
shader programs the page made, and the vertex shader runs SwiftShader's cache makes
(converter/gltf/passes/vertex_cache.py's simulation), and the time to the first frame's pixels of a
page with one widget (bench/bench_widget.py's page and measure, unthrottled: a routed answer skips
the network, so this is the CPU's part: decoding, shader programs, the first draws). Prints the
figures; writes nothing.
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

from bench.bench_edit import DRAW_JS, SETUP_JS  # noqa: E402
from bench.serve import serve  # noqa: E402

ROUNDS = 5


class _Routed:
    """A browser whose new contexts get `avatar` (bytes) for the avatar request."""

    def __init__(self, browser, avatar: bytes) -> None:
        self.browser, self.avatar = browser, avatar

    def new_context(self, **kwargs):
        context = self.browser.new_context(**kwargs)
        context.route("**/assets/avatar.glb",
                      lambda route: route.fulfill(body=self.avatar, content_type="model/gltf-binary"))
        return context


def _runs(data: bytes) -> int:
    from converter.gltf import accessor_values, read_glb
    from converter.gltf.passes.vertex_cache import simulated_runs

    doc = read_glb(data)
    return sum(simulated_runs(accessor_values(doc, p["indices"]).astype(int))
               for m in doc.json["meshes"] for p in m["primitives"])


def _draw(browser, base: str, mms: str, avatar: bytes) -> dict:
    page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)
    page.route("**/assets/avatar.glb",
               lambda route: route.fulfill(body=avatar, content_type="model/gltf-binary"))
    try:
        page.goto(f"{base}/")
        page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=60_000)
        page.evaluate("(t) => window.mmsEditor.setText(t)", mms)
        page.wait_for_function("window.mmsEditor.state.realized >= 1", timeout=120_000)
        page.evaluate(SETUP_JS)
        out = page.evaluate(DRAW_JS)
        out["programs"] = page.evaluate("window.mmsEditor.player.renderer.info.programs.length")
        out["canvas"] = page.evaluate("((c) => `${c.width}x${c.height}`)(window.mmsEditor.player.canvas)")
        return out
    finally:
        page.close()


def main() -> None:
    import tempfile

    import brotli
    from conftest import serve_folder
    from playwright.sync_api import sync_playwright
    from test_web_support import EXAMPLES, build_web

    from bench.bench_widget import PAGE, load_page
    from converter.avatar import avatar_path, web_avatar_path
    from converter.avatar.web import web_avatar_glb
    from server import create_app
    from server.browser import launch_chromium

    avatars = {"before": web_avatar_glb(avatar_path().read_bytes(), draw_passes=False),
               "after": web_avatar_path().read_bytes()}
    build_web()
    app = create_app({"web_dist": str(ROOT / "web" / "dist")})
    httpd, base = serve(app)
    mms = (EXAMPLES / "FingerAlphabet.mms.csv").read_text(encoding="utf-8")
    got: dict[str, list[dict]] = {k: [] for k in avatars}
    first: dict[str, list[dict]] = {k: [] for k in avatars}
    widget = (EXAMPLES / "role-shift.mms.csv").read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory() as folder, serve_folder(folder) as other, sync_playwright() as pw:
        page = PAGE.format(mms=html.escape(widget, quote=True), w=360, h=480, server=base)
        (Path(folder) / "one.html").write_text(page, encoding="utf-8")
        browser = launch_chromium(pw)
        load_page(browser, f"{other}/one.html", mbit=None)  # warms the server's caches
        for _ in range(ROUNDS):
            for name, data in avatars.items():
                got[name].append(_draw(browser, base, mms, data))
                first[name].append(load_page(_Routed(browser, data), f"{other}/one.html", mbit=None))
        browser.close()
    httpd.shutdown()

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores shared with other work, headless Chromium"
          f" with SwiftShader (software WebGL); editor canvas {got['after'][0]['canvas']}, FingerAlphabet"
          f" paused in row 2; {ROUNDS} rounds, before and after interleaved")
    for name, data in avatars.items():
        whole = statistics.median(r["whole"] for r in got[name])
        stage = statistics.median(r["stage"] for r in got[name])
        rounds = ", ".join(f"{r['whole']:.0f}" for r in got[name])
        print(f"- {name}: one frame drawn and read back, paused: {whole:.0f} ms, of which {stage:.0f} ms"
              f" with the avatar hidden (the avatar {whole - stage:.0f} ms; rounds: {rounds} ms);"
              f" {got[name][0]['programs']} shader programs; {len(data):,} B, brotli"
              f" {len(brotli.compress(data, quality=11)):,} B; simulated vertex shader runs {_runs(data):,}")
        warm = statistics.median(r["marks"].get("warm-up-drawn", 0) for r in first[name])
        print(f"  first frame of a widget page, unthrottled (median of {ROUNDS}): pixels"
              f" {statistics.median(r['drawn_ms'] for r in first[name]):.0f} ms, ready"
              f" {statistics.median(r['ready_ms'] for r in first[name]):.0f} ms, warm-up drawn {warm:.0f} ms")

if __name__ == "__main__":
    main()
