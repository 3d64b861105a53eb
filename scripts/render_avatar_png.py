"""Render the default avatar to a PNG through the viewer page (web/viewer/), in headless Chromium.

    .venv/bin/python scripts/render_avatar_png.py [-o docs/img/avatar.png] [--panel 400x600]
        [--src /assets/avatar/avatar.glb]

Three panels side by side: the rest pose (A-pose, full body), a demonstration pose (upper body:
right forearm raised, fingers curled, jaw a little open, smiling, brows up) and its face close up,
so skinning and face morphs can be checked by eye. Pixels come from the viewer's `pixels()` and
are written with converter.avatar.png (no imaging library needed).
"""

from __future__ import annotations

import argparse
import base64
import functools
import http.server
import sys
import threading
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.avatar import load_avatar_skeleton  # noqa: E402
from converter.avatar.png import encode_png  # noqa: E402
from converter.avatar.poses import fist, raised_forearm  # noqa: E402
from server.browser import launch_chromium  # noqa: E402


def demo_pose() -> tuple[dict[str, list[float]], dict[str, float]]:
    """Local joint rotations (xyzw) and face weights of the demonstration pose."""
    skel = load_avatar_skeleton()
    pose = {**raised_forearm(skel, "r"), **fist(skel, "r")}
    face = {"jawOpen": 0.25, "mouthSmileLeft": 0.5, "mouthSmileRight": 0.5, "browInnerUp": 0.3}
    return pose, face


class _Quiet(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".mjs": "text/javascript", ".glb": "model/gltf-binary"}

    def log_message(self, *args) -> None:
        pass


def _grab(page) -> np.ndarray:
    got = page.evaluate("() => viewer.pixels()")
    rgba = np.frombuffer(base64.b64decode(got["rgba"]), dtype=np.uint8)
    return rgba.reshape(got["height"], got["width"], 4)[..., :3]


def render_panels(panel: tuple[int, int], src: str | None) -> np.ndarray:
    """(H, 3W, 3) uint8: rest pose | demo pose | demo pose's face."""
    from playwright.sync_api import sync_playwright

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(ROOT)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": panel[0], "height": panel[1]})
            query = "?view=full" + (f"&src={src}" if src else "")
            page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html{query}")
            page.evaluate("() => viewer.ready")
            rest = _grab(page)
            pose, face = demo_pose()
            page.evaluate("([p, f]) => { viewer.setPose(p); viewer.setMorphs(f); viewer.setView('upper'); }",
                          [pose, face])
            demo = _grab(page)
            page.evaluate("() => viewer.setView('face')")
            face_close = _grab(page)
            browser.close()
    finally:
        httpd.shutdown()
    return np.concatenate([rest, demo, face_close], axis=1)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "img" / "avatar.png")
    ap.add_argument("--panel", default="400x600", help="WIDTHxHEIGHT of each panel, in pixels")
    ap.add_argument("--src", default=None, help="GLB URL relative to the repository root")
    args = ap.parse_args(argv)
    try:
        w, h = (int(v) for v in args.panel.lower().split("x"))
    except ValueError:
        ap.error(f"--panel must look like 400x600, got {args.panel!r}")
    image = render_panels((w, h), args.src)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_bytes(encode_png(image))
    print(args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
