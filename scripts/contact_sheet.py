"""Render a contact sheet of dictionary handshapes on the avatar, through the viewer page (web/viewer/).

    .venv/bin/python scripts/contact_sheet.py [-o docs/img/finger-alphabet.png] [--dictionary DIR]
        [--glosses fa:A,fa:B,...] [--columns 8] [--cell 200] [--azimuth -30] [--elevation 10] [--full]

Each cell poses the avatar in the gloss's mid-stroke frame (the middle of its key poses, index.json
`extra.stroke`), or with --strip N in N frames spread over the clip, and frames the right hand (or,
with --full, the upper body). Default: the DGS finger alphabet of the built-in stack.
"""

from __future__ import annotations

import argparse
import functools
import html
import http.server
import sys
import threading
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.dictionary import Dictionary, load_dictionary  # noqa: E402
from converter.face import ARKIT_BLENDSHAPES  # noqa: E402
from converter.gloss import GlossRef  # noqa: E402
from server.browser import launch_chromium  # noqa: E402

LETTERS = [*"ABCDEFGHIJKLMNOPQRSTUVWXYZ", "AUM", "OUM", "UUM", "SCH", "SS"]


class _Quiet(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".mjs": "text/javascript", ".glb": "model/gltf-binary"}

    def log_message(self, *args) -> None:
        pass


def frames_to_show(d: Dictionary, gloss: GlossRef, strip: int) -> list[int]:
    """The mid-stroke frame (strip 0), or `strip` frames evenly over the whole clip."""
    entry = d.entry(gloss)
    if entry is None:
        raise ValueError(f"gloss {gloss} is not in the dictionary")
    if strip > 0:
        return [int(round(x)) for x in np.linspace(0, entry.frames - 1, strip)]
    start, end = entry.extra.get("stroke", (0.0, entry.duration))
    return [min(entry.frames - 1, int(round((start + end) / 2 * entry.fps)))]


def pose_at(d: Dictionary, gloss: GlossRef, k: int) -> tuple[dict[str, list[float]], dict[str, float]]:
    """Local rotations by joint name and face weights of frame k of the gloss's clip."""
    clip = d.clip(gloss)
    pose = {n: [float(v) for v in clip.rotations[k, j]] for j, n in enumerate(d.skeleton.names)}
    face = {n: float(w) for n, w in zip(ARKIT_BLENDSHAPES, clip.face[k], strict=True) if w > 0}
    return pose, face


def render_cells(d: Dictionary, requests: list[tuple[GlossRef, int]], cell: int, azimuth: float,
                 elevation: float, full: bool, page_html=None) -> list[str]:
    """PNG data URLs of the avatar in frame k of each (gloss, k), framed on the right hand (or the upper
    body); then, when `page_html(urls)` is given, that page's screenshot as PNG bytes (last item)."""
    from playwright.sync_api import sync_playwright

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(ROOT)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    urls: list = []
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": cell, "height": cell})
            page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html?view=upper")
            page.evaluate("() => viewer.ready")
            page.evaluate("() => { document.getElementById('status').style.display = 'none'; }")
            hand = d.skeleton.roles.get("rightMiddleProximal", "middle_01_r")
            for g, k in requests:
                pose, face = pose_at(d, g, k)
                urls.append(page.evaluate(
                    """([p, f, full, hand, az, el]) => {
                        viewer.reset(); viewer.setPose(p); if (Object.keys(f).length) viewer.setMorphs(f);
                        if (full) viewer.setView("upper"); else viewer.frameJoint(hand, 0.22, az, el);
                        return document.getElementById("viewer").toDataURL("image/png");
                    }""",
                    [pose, face, full, hand, azimuth, elevation],
                ))
            if page_html is not None:
                html_text, width, height = page_html(urls)
                page.set_viewport_size({"width": width, "height": height})
                page.set_content(html_text)
                urls.append(page.screenshot(full_page=True))
            browser.close()
    finally:
        httpd.shutdown()
    return urls


def render_sheet(out: Path, d: Dictionary, glosses: list[GlossRef], columns: int, cell: int,
                 azimuth: float, elevation: float, full: bool, strip: int = 0) -> Path:
    requests = [(gl, k) for gl in glosses for k in frames_to_show(d, gl, strip)]
    names = [f"{g} @{k}" if strip else str(g) for g, k in requests]

    def sheet(urls: list[str]) -> tuple[str, int, int]:
        cells = "".join(
            f'<figure><img src="{u}"><figcaption>{html.escape(n)}</figcaption></figure>'
            for n, u in zip(names, urls, strict=True)
        )
        text = (
            "<style>body{margin:0;background:#fff;font:600 15px system-ui,sans-serif}"
            f"main{{display:grid;grid-template-columns:repeat({columns},{cell}px);gap:4px;padding:6px}}"
            "figure{margin:0;position:relative}img{display:block;width:100%}"
            "figcaption{position:absolute;left:5px;top:4px;color:#fff;background:#0009;"
            "padding:1px 5px;border-radius:3px}"
            "p{margin:4px 8px 8px;font-weight:400;font-size:12px;color:#444}</style>"
            f"<main>{cells}</main><p>{html.escape(d.name)}"
            f"{' (synthetic, not validated by signers)' if d.meta.get('synthetic') else ''}: "
            f"{'frames over each clip' if strip else 'mid-stroke frame of each gloss'} "
            "on the default avatar.</p>"
        )
        rows = -(-len(urls) // columns)
        return text, columns * (cell + 4) + 12, rows * (cell + 4) + 40

    png = render_cells(d, requests, cell, azimuth, elevation, full, sheet)[-1]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(png)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "img" / "finger-alphabet.png")
    ap.add_argument("--dictionary", default=None, help="dictionary folder (default: the built-in stack)")
    ap.add_argument("--glosses", default=None, help="comma-separated glosses (default: the finger alphabet)")
    ap.add_argument("--columns", type=int, default=8)
    ap.add_argument("--cell", type=int, default=200, help="cell size in pixels")
    ap.add_argument("--azimuth", type=float, default=-30.0,
                    help="degrees; 0 = from the front, negative = from the signer's right")
    ap.add_argument("--elevation", type=float, default=10.0)
    ap.add_argument("--full", action="store_true", help="frame the upper body instead of the hand")
    ap.add_argument("--strip", type=int, default=0, help="show N frames over each clip, not mid-stroke")
    args = ap.parse_args(argv)
    d = load_dictionary(args.dictionary)
    names = args.glosses.split(",") if args.glosses else [f"fa:{x}" for x in LETTERS]
    glosses = [GlossRef.parse(n) for n in names]
    out = render_sheet(args.output, d, glosses, args.columns, args.cell, args.azimuth, args.elevation,
                       args.full, args.strip)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
