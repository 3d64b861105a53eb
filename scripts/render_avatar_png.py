"""Render the default avatar to a PNG through the viewer page (web/viewer/), in headless Chromium.

    .venv/bin/python scripts/render_avatar_png.py [-o docs/img/avatar.png] [--view full|upper|face]
        [--pose rest|demo] [--size 640x800] [--src /assets/avatar/avatar.glb]

`demo` curls the right hand's fingers, opens the jaw a little and smiles, so skinning and face
morphs are visible in the picture.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.avatar import load_avatar_skeleton  # noqa: E402
from converter.avatar.poses import fist, raised_forearm  # noqa: E402
from server.browser import launch_chromium  # noqa: E402


def demo_pose() -> tuple[dict[str, list[float]], dict[str, float]]:
    """Local joint rotations (xyzw) and face weights of the demonstration pose."""
    skel = load_avatar_skeleton()
    pose = {**raised_forearm(skel, "r"), **fist(skel, "r")}
    face = {"jawOpen": 0.3, "mouthSmileLeft": 0.4, "mouthSmileRight": 0.4, "browInnerUp": 0.3}
    return pose, face


class _Quiet(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".mjs": "text/javascript", ".glb": "model/gltf-binary"}

    def log_message(self, *args) -> None:
        pass


def render_png(out: Path, view: str, pose_name: str, size: tuple[int, int], src: str | None) -> Path:
    from playwright.sync_api import sync_playwright

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(ROOT)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": size[0], "height": size[1]})
            query = f"?view={view}" + (f"&src={src}" if src else "")
            page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html{query}")
            page.evaluate("() => viewer.ready")
            if pose_name == "demo":
                pose, face = demo_pose()
                page.evaluate("([p, f]) => { viewer.setPose(p); viewer.setMorphs(f); }", [pose, face])
            page.evaluate("() => { document.getElementById('status').style.display = 'none'; }")
            out.parent.mkdir(parents=True, exist_ok=True)
            page.locator("#viewer").screenshot(path=str(out))
            browser.close()
    finally:
        httpd.shutdown()
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "img" / "avatar.png")
    ap.add_argument("--view", choices=("full", "upper", "face"), default="full")
    ap.add_argument("--pose", choices=("rest", "demo"), default="rest")
    ap.add_argument("--size", default="640x800", help="WIDTHxHEIGHT in pixels")
    ap.add_argument("--src", default=None, help="GLB URL relative to the repository root")
    args = ap.parse_args(argv)
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        ap.error(f"--size must look like 640x800, got {args.size!r}")
    print(render_png(args.output, args.view, args.pose, (w, h), args.src))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
