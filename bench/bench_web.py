"""Web player figures in headless Chromium (software WebGL here), against the real server.

- per-frame JavaScript time: performance.now() around the player's update (mixer.setTime + world
  matrices) and render (skinning and draw submission), over every frame of a 10-row MMS at 60 fps,
  also with a gl.finish-like read-back so the software rasteriser's own time is included;
- paste to first frame: from putting a 10-row MMS into the editor to the first frame of its animation
  drawn (the editor's 300 ms typing debounce included, and without it).

Prints the figures and rewrites its own section of docs/performance.md.
"""

from __future__ import annotations

import platform
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from bench.docs_section import write_section  # noqa: E402
from bench.serve import serve  # noqa: E402
from bench.timings import summary  # noqa: E402

SECTION = "## Web player (bench/bench_web.py)"

FRAME_JS = """async ({finish}) => {
  const p = window.mmsEditor.player;
  p.pause();
  const gl = p.renderer.getContext();
  const px = new Uint8Array(4);
  const n = Math.floor(p.duration * 60);
  const update = [], render = [], total = [];
  const step = Math.max(1, Math.floor(n / 150)); // ~150 frames spread over the animation
  const start = performance.now();
  let count = 0;
  for (let k = 0; k <= n; k += step) {
    count++;
    const t0 = performance.now();
    p.seek(k / 60);
    if (finish) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const t1 = performance.now();
    update.push(p.lastFrame.updateMs); render.push(p.lastFrame.renderMs); total.push(t1 - t0);
  }
  const mean = (performance.now() - start) / count;
  // performance.now() is coarse (0.1 ms) here: the pose update alone, timed over every frame at once.
  const u0 = performance.now();
  for (let k = 0; k <= n; k++) { p._time = k / 60; p._pose(); }
  const poseMean = (performance.now() - u0) / (n + 1);
  return {update, render, total, frames: n + 1, sampled: count, mean, poseMean};
}"""

# The player draws the new animation's first frame (seek) just before it dispatches "load".
PASTE_JS = """async (text) => {
  const ed = window.mmsEditor;
  return await new Promise((resolve) => {
    const t0 = performance.now();
    const onLoad = () => {
      ed.player.removeEventListener('load', onLoad);
      resolve({total: performance.now() - t0});
    };
    ed.player.addEventListener('load', onLoad);
    ed.setText(text);
  });
}"""


def ten_row_mms(glosses: list[str]) -> str:
    rows = [f"{g},100%,0.4" for g in (glosses * 10)[:10]]
    return "maingloss,duration,transition\n" + "\n".join(rows) + "\n"


def stats(xs: list[float]) -> str:
    return summary(xs, digits=2)


def main() -> None:
    from playwright.sync_api import sync_playwright
    from test_web_support import build_web

    from server import create_app
    from server.browser import launch_chromium

    build_web()
    app = create_app()
    httpd, base = serve(app)
    client = app.test_client()
    listing = client.get("/api/dictionary").get_json()
    names = [g["gloss"] for g in listing["glosses"] if g.get("class", "signs") == "signs"]
    mms = ten_row_mms(names[:5] or [g["gloss"] for g in listing["glosses"][:5]])

    with sync_playwright() as pw:
        browser = launch_chromium(pw)
        # bypass_csp: the editor's policy forbids eval, which Playwright's string predicates use
        page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)
        page.goto(f"{base}/")
        page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=60_000)
        canvas = page.evaluate("((c) => [c.width, c.height])(window.mmsEditor.player.canvas)")
        paste = [page.evaluate(PASTE_JS, mms.replace("0.4", f"0.4{i}")) for i in range(5)]
        fast = page.evaluate(FRAME_JS, {"finish": False})
        synced = page.evaluate(FRAME_JS, {"finish": True})
        browser.close()
    httpd.shutdown()

    lines = [
        f"- machine: {platform.machine()}, {platform.system()}, headless Chromium with SwiftShader"
        f" (software WebGL); canvas {canvas[0]}x{canvas[1]}",
        f"- 10-row MMS ({fast['frames']} frames at 60 fps; {fast['sampled']} of them timed), per frame:",
        f"  - update (mixer.setTime + matrices): {stats(fast['update'])};"
        f" mean over all frames {fast['poseMean'] * 1000:.0f} µs",
        f"  - render call (skinning + draw submission): {stats(fast['render'])}",
        f"  - update + render, page-side performance.now: {stats(fast['total'])}, mean {fast['mean']:.2f} ms",
        f"  - update + render + pixel read-back (software rasteriser finished): {stats(synced['total'])}",
        f"- paste to first frame (5 runs): {stats([p['total'] for p in paste])}"
        f" (includes the editor's 300 ms typing debounce);"
        f" without it {stats([p['total'] - 300 for p in paste])}",
    ]
    print(SECTION)
    print("\n".join(lines))
    write_section(ROOT / "docs" / "performance.md", SECTION, "\n".join(lines))


if __name__ == "__main__":
    main()
