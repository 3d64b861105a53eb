"""Edit to pixel in the editor (headless Chromium, software WebGL here), against the real server.

A 42-row MMS (web/public/examples/FingerAlphabet.mms.csv) is open, the playhead in row 2, paused; an
inflection slider of row 2 (domhandrelocy) is moved (one `input` event) and the clock stops when the
player has drawn the new frame and a read-back of the drawing buffer (gl.readPixels in the task that
drew it) differs from the frame before. Then the same with the hand paths shown. Also:
how many requests an edit makes, the /api/edit round trip alone (Resource Timing), and for comparison
the three requests an edit made before (/api/check, /api/realize?format=glb, ?format=paths) timed
from the page.

Prints the figures; `--write` also rewrites its section of docs/web.md.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from bench.docs_section import write_section  # noqa: E402
from bench.serve import serve  # noqa: E402
from bench.timings import summary  # noqa: E402

SECTION = "## Edit to pixel (bench/bench_edit.py)"
RUNS = 12

SETUP_JS = """async () => {
  const ed = window.mmsEditor;
  const rows = ed.player.rows.filter((r) => r.part_of === null);
  const t = (rows[1].start + rows[1].end) / 2;
  ed.player.pause();
  ed.player.seek(t);
  return t;
}"""

# One slider move: resolves when the frame drawn after the edit differs from the one before.
EDIT_JS = """async (value) => {
  const ed = window.mmsEditor;
  const p = ed.player;
  // The drawing buffer read straight from the WebGL context, in the task that drew it (a 2D canvas
  // copy + getImageData costs ~300 ms in SwiftShader, more than the edit itself).
  const gl = p.renderer.getContext();
  const snap = () => {
    const out = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
    gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, out);
    return out;
  };
  p.render();
  const before = snap();
  const slider = document.querySelector('input[type=range][data-column="domhandrelocy"]');
  performance.clearResourceTimings();
  const requests = () => performance.getEntriesByType('resource').filter((e) => e.name.includes('/api/'));
  return await new Promise((resolve) => {
    const onLoad = () => {
      const r0 = performance.now();
      const after = snap(); // the frame setAnimation has just drawn (same task: the buffer is intact)
      const readback = performance.now() - r0; // waits for the software rasteriser: the frame's GPU time
      let changed = 0;
      for (let i = 0; i < after.length; i += 4) {
        if (after[i] !== before[i] || after[i + 1] !== before[i + 1]) changed++;
      }
      const t1 = performance.now();
      p.removeEventListener('load', onLoad);
      const req = requests();
      const r = req[0];
      resolve({ total: t1 - t0, changed, requests: req.map((e) => e.name.replace(location.origin, '')),
        roundTrip: r ? r.responseEnd - r.startTime : null,
        // where the time goes: input -> request sent, server (request sent -> first byte), download,
        // response -> new frame drawn (GLB read, clip bound, page redrawn), and of that the frame's
        // drawing (its draw calls + the read-back, which waits for the rasteriser)
        parts: r ? { input: r.startTime - t0, server: r.responseStart - r.startTime,
          download: r.responseEnd - r.responseStart, client: t1 - r.responseEnd,
          render: p.lastFrame.renderMs + readback } : null,
        bytes: r ? r.encodedBodySize : null });
    };
    p.addEventListener('load', onLoad);
    const t0 = performance.now();
    slider.value = String(value);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  });
}"""

# One paused frame drawn and read back (median of 7): the whole view, and with the avatar hidden (the
# stage alone), to tell the software rasteriser's share of an edit from the rest.
DRAW_JS = """() => {
  const p = window.mmsEditor.player;
  const gl = p.renderer.getContext();
  const buf = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
  const draw = () => {
    const ts = [];
    for (let i = 0; i < 7; i++) {
      const t0 = performance.now();
      p.render();
      gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, buf);
      ts.push(performance.now() - t0);
    }
    return ts.sort((a, b) => a - b)[3];
  };
  const whole = draw();
  p.avatar.visible = false;
  const stage = draw();
  p.avatar.visible = true;
  p.render();
  return { whole, stage };
}"""

# The requests one edit cost before /api/edit: check, realise, hand paths (sequential, as the editor did).
BEFORE_JS = """async () => {
  const mms = window.mmsEditor.doc.text;
  const post = (url) => fetch(url, { method: 'POST', body: mms, headers: { 'Content-Type': 'text/csv' } })
    .then((r) => r.arrayBuffer());
  const t0 = performance.now();
  await post('/api/check');
  const t1 = performance.now();
  await post('/api/realize?format=glb');
  const t2 = performance.now();
  await post('/api/realize?format=paths');
  const t3 = performance.now();
  return { check: t1 - t0, realize: t2 - t1, paths: t3 - t2, total: t3 - t0 };
}"""


def stats(xs: list[float]) -> str:
    return summary(xs, digits=0, best=True)


def slider_edits(page) -> list[dict]:
    edits = []
    for i in range(RUNS + 2):
        edits.append(page.evaluate(EDIT_JS, 6 + (i % 2) * 6))  # 6 cm, 12 cm, 6 cm, ...
        page.wait_for_timeout(150)  # let the editor settle (status, autosave) between edits
    return edits[2:]  # the first two warm up the server's caches and the page's JIT


def figures(title: str, edits: list[dict]) -> list[str]:
    """The slider-to-pixel summary and where its median goes."""
    med = {k: statistics.median(e["parts"][k] for e in edits) for k in edits[0]["parts"]}
    kb = statistics.median(e["bytes"] for e in edits) / 1000
    return [
        f"- {title} ({len(edits)} edits): {stats([e['total'] for e in edits])}",
        f"  - of which the /api/edit round trip (plan + realise + GLB on the server, transfer):"
        f" {stats([e['roundTrip'] for e in edits])}",
        f"  - medians: input to request {med['input']:.0f} ms, server (request to first byte)"
        f" {med['server']:.0f} ms, download {med['download']:.0f} ms ({kb:.0f} kB), response to drawn"
        f" frame {med['client']:.0f} ms (of which drawing the frame {med['render']:.0f} ms)",
    ]


def server_stages(mms: bytes, runs: int = 9) -> dict[str, float]:
    """Median ms of the edit's server work in this process (what a compute worker does): plan,
    realise, and the whole task with and without the hand paths (the GLB is the rest). Every call
    gets row 2's hand relocation moved a little further (a slider's next value): the engine keeps
    the pieces of earlier realisations (converter/realize/pieces.py), and the same MMS again would
    find every one of them."""
    from test_realize_pieces import edited

    from converter.pipeline import PlanOptions, RealizeOptions
    from server import tasks
    from server.config import ServerConfig
    from server.engine import Engine

    engine = Engine(ServerConfig())
    times: dict[str, list[float]] = {}
    text = mms.decode("utf-8")
    values = iter(range(1, 10**6))

    def timed(name, fn):
        t0 = time.perf_counter()
        out = fn()
        times.setdefault(name, []).append((time.perf_counter() - t0) * 1000)
        return out

    def nxt() -> bytes:
        return edited(text, 2, 0.01 * next(values)).encode("utf-8")

    for _ in range(runs + 2):  # the first two warm up (and fill the engine's caches, as a worker's)
        mmss = [nxt() for _ in range(3)]  # (made before the clock starts)
        planned = timed("plan", lambda m=mmss[0]: engine.plan(m, PlanOptions()))
        timed("realise", lambda p=planned.plan: engine.realize_plan(p, RealizeOptions()))
        timed("edit", lambda m=mmss[1]: tasks.edit(engine, m, PlanOptions(), RealizeOptions(), False, None))
        timed("edit+paths",
              lambda m=mmss[2]: tasks.edit(engine, m, PlanOptions(), RealizeOptions(), True, None))
    return {k: statistics.median(v[2:]) for k, v in times.items()}


def main() -> None:
    from playwright.sync_api import sync_playwright
    from test_web_support import EXAMPLES, build_web

    from server import create_app
    from server.browser import launch_chromium

    build_web()
    app = create_app({"web_dist": str(ROOT / "web" / "dist")})
    httpd, base = serve(app)
    mms = (EXAMPLES / "FingerAlphabet.mms.csv").read_text(encoding="utf-8")

    with sync_playwright() as pw:
        browser = launch_chromium(pw)
        page = browser.new_page(viewport={"width": 1280, "height": 800}, bypass_csp=True)
        page.goto(f"{base}/")
        page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=60_000)
        page.evaluate("(t) => window.mmsEditor.setText(t)", mms)
        page.wait_for_function("window.mmsEditor.state.realized >= 1", timeout=120_000)
        rows = page.evaluate("window.mmsEditor.player.rows.filter((r) => r.part_of === null).length")
        canvas = page.evaluate("((c) => [c.width, c.height])(window.mmsEditor.player.canvas)")
        page.click("[data-tab=table]")
        page.click('.mms-table tbody tr[data-row="2"] td.rownum')
        page.click("[data-side=tuning]")
        page.evaluate(SETUP_JS)
        edits = slider_edits(page)
        page.click("label:has(#paths)")  # the hand paths shown: they come in the same answer
        page.wait_for_function("window.mmsEditor.player.handPaths.paths.size > 0", timeout=60_000)
        with_paths = slider_edits(page)
        before = [page.evaluate(BEFORE_JS) for _ in range(5)]
        drawing = page.evaluate(DRAW_JS)
        edited = page.evaluate("window.mmsEditor.doc.text").encode("utf-8")  # what the server got
        browser.close()
    httpd.shutdown()
    inproc = server_stages(edited)

    assert all(e["changed"] > 0 for e in edits + with_paths), "an edit did not change the frame"
    requests = sorted({len(e["requests"]) for e in edits + with_paths})
    lines = [
        f"- machine: {platform.machine()}, {os.cpu_count()} cores shared with other work,"
        f" headless Chromium with SwiftShader (software WebGL); canvas {canvas[0]}x{canvas[1]};"
        f" {rows}-row MMS (FingerAlphabet)",
        *figures("slider change to changed pixel", edits),
        *figures("the same with the hand paths shown", with_paths),
        f"- requests per edit: {', '.join(map(str, requests))} ({edits[0]['requests'][0].split('?')[0]})",
        f"- one frame drawn and read back, paused (median of 7): {drawing['whole']:.0f} ms, of which"
        f" {drawing['stage']:.0f} ms with the avatar hidden (background, floor, clear)",
        f"- the server's part in one process (medians): plan {inproc['plan']:.0f} ms, realise"
        f" {inproc['realise']:.0f} ms, plan + realise + GLB {inproc['edit']:.0f} ms, with the hand paths"
        f" {inproc['edit+paths']:.0f} ms",
        f"- before (the three requests of an edit: check, realize, paths):"
        f" {stats([b['total'] for b in before])}"
        f" (check {statistics.median(b['check'] for b in before):.0f} ms, realize"
        f" {statistics.median(b['realize'] for b in before):.0f} ms, paths"
        f" {statistics.median(b['paths'] for b in before):.0f} ms, medians)",
    ]
    print(SECTION)
    print("\n".join(lines))
    if "--write" in sys.argv:
        write_section(ROOT / "docs" / "web.md", SECTION, "\n".join(lines))


if __name__ == "__main__":
    main()
