"""Shared fixtures and helpers of the web end-to-end tests (imported by tests/test_web_*.py).

The real server (server.create_app) runs in a thread on a free port; web/dist is built first when it
is missing or older than its sources.
"""

from __future__ import annotations

import shutil
import subprocess
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from conftest import serve_folder

ROOT = Path(__file__).resolve().parent.parent
WEB = ROOT / "web"
DIST = WEB / "dist"
EXAMPLES = WEB / "public" / "examples"
SOURCES = [WEB / "src", WEB / "public", WEB / "index.html", WEB / "render.html", ROOT / "vite.config.js",
           ROOT / "package.json"]
OUTPUTS = [DIST / "index.html", DIST / "render.html", DIST / "mms-player.js"]


def _newest(paths: list[Path]) -> float:
    times = []
    for p in paths:
        if p.is_dir():
            times += [f.stat().st_mtime for f in p.rglob("*") if f.is_file() and "export" not in f.parts]
        elif p.exists():
            times.append(p.stat().st_mtime)
    return max(times, default=0.0)


def build_web() -> None:
    """`npm run build` when web/dist is missing or stale (the export folder is S's, built elsewhere)."""
    if all(p.exists() for p in OUTPUTS) and min(p.stat().st_mtime for p in OUTPUTS) >= _newest(SOURCES):
        return
    npm = shutil.which("npm")
    if npm is None:
        pytest.skip("npm is not installed: cannot build web/dist")
    done = subprocess.run([npm, "run", "build"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"npm run build failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"


@pytest.fixture(scope="session")
def web_build() -> Path:
    build_web()
    return DIST


@pytest.fixture(scope="session")
def live_server(web_build):
    """Base URL of the real Flask app (create_app) served by werkzeug on a free port."""
    from werkzeug.serving import make_server

    from server import create_app

    app = create_app({"web_dist": str(web_build)})
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_port}"
    httpd.shutdown()


@pytest.fixture(scope="session")
def other_origin(tmp_path_factory):
    """(base URL, folder) of a second static server: a page of another origin than the player's server."""
    folder = tmp_path_factory.mktemp("other-origin")
    with serve_folder(folder) as url:
        yield url, folder


def example(name: str) -> str:
    return (EXAMPLES / name).read_text(encoding="utf-8")


# Renders the player's frame at time t and reads the canvas back in the same task (a screenshot of
# the WebGL canvas, overlays excluded): base64 RGBA, width, height.
# A JS function: a canvas's pixels as {b64 (RGBA rows, top first), width, height}, copied in the task
# that drew them (the drawing buffer is not kept after it).
CANVAS_PIXELS_JS = """function canvasPixels(c) {
  const out = document.createElement('canvas');
  out.width = c.width; out.height = c.height;
  const ctx = out.getContext('2d');
  ctx.drawImage(c, 0, 0);
  const data = ctx.getImageData(0, 0, out.width, out.height).data;
  let s = '';
  for (let i = 0; i < data.length; i += 0x8000) {
    s += String.fromCharCode.apply(null, data.subarray(i, i + 0x8000));
  }
  return {b64: btoa(s), width: out.width, height: out.height};
}"""

GRAB_JS = """async ({t, expr}) => {
  /* canvasPixels */
  const player = eval(expr);
  player.pause();
  player.seek(t);
  return canvasPixels(player.canvas);
}""".replace("/* canvasPixels */", CANVAS_PIXELS_JS)


def grab(page, t: float, expr: str = "window.mmsEditor.player") -> np.ndarray:
    """The player's rendered frame at time t as an (H, W, 3) uint8 array."""
    import base64

    r = page.evaluate(GRAB_JS, {"t": t, "expr": expr})
    rgba = np.frombuffer(base64.b64decode(r["b64"]), np.uint8).reshape(r["height"], r["width"], 4)
    return rgba[:, :, :3].copy()


def one_widget_page(server: str, mms: str, size: int, camera: str | None = None) -> str:
    """A page holding one square captionless <mms-player> of `size` px playing `mms`, recording its
    ready and error events in window.events."""
    import json

    cam = f' camera="{camera}"' if camera else ""
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>one widget</title></head>
<body style="margin:0"><mms-player id="w"{cam} nocaption style="width:{size}px;height:{size}px">
</mms-player><script type="module">
  import '{server}/mms-player.js';
  window.events = [];
  const el = document.getElementById('w');
  for (const type of ['ready', 'error']) el.addEventListener(type, (e) => window.events.push({{type}}));
  el.setAttribute('mms', {json.dumps(mms)});
</script></body></html>"""


# Both widgets of a test page are ready.
TWO_READY = "window.events && window.events.filter((e) => e.type === 'ready').length === 2"


@contextmanager
def page_on(browser, url: str, viewport: tuple[int, int], ready: str, timeout: float = 60_000) -> Iterator:
    """A page at `url`, once `ready` (a JS expression) holds; on leaving, closed and checked to have
    raised no error."""
    page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(url)
        page.wait_for_function(ready, timeout=timeout)
        yield page
    finally:
        page.close()
    assert not errors, f"errors in the page: {errors}"


def widget_events(page, id_: str, type_: str) -> list:
    """The events a test page recorded in window.events for the widget `id_`."""
    return page.evaluate("([id, type]) => window.events.filter((e) => e.id === id && e.type === type)",
                         [id_, type_])
