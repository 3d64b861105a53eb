"""Render a contact sheet of dictionary handshapes on the avatar, through the viewer page (web/viewer/).

    .venv/bin/python scripts/contact_sheet.py [-o docs/img/finger-alphabet.png] [--dictionary DIR]
        [--glosses fa:A,fa:B,...] [--columns 8] [--cell 200] [--azimuth -30] [--elevation 10] [--full]
    .venv/bin/python scripts/contact_sheet.py --dictionary assets/dictionary/hamnosys --notation 40
        --cell 120 -o docs/img/hamnosys-sheet.png       # signs made from HamNoSys, with their notation

Each cell poses the avatar in the gloss's mid-stroke frame (the middle of its key poses, index.json
`extra.stroke`), or with --strip N in N frames spread over the clip, and frames the right hand (or,
with --full, the upper body). Default: the DGS finger alphabet of the built-in stack.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import html
import http.server
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.dictionary import Dictionary, load_dictionary  # noqa: E402
from converter.face import ARKIT_BLENDSHAPES  # noqa: E402
from converter.gloss import GlossRef  # noqa: E402
from converter.hamnosys.fields import notation_fields  # noqa: E402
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


@contextlib.contextmanager
def viewer_page(cell: int) -> Iterator:
    """A headless page on the viewer (web/viewer/), served from the repository, avatar ready."""
    from playwright.sync_api import sync_playwright

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(ROOT)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": cell, "height": cell})
            page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html?view=upper")
            page.evaluate("() => viewer.ready")
            page.evaluate("() => { document.getElementById('status').style.display = 'none'; }")
            yield page
            browser.close()
    finally:
        httpd.shutdown()


def render_sheet(out: Path, d: Dictionary, glosses: list[GlossRef], columns: int, cell: int,
                 azimuth: float, elevation: float, full: bool, strip: int = 0) -> Path:
    images = []
    with viewer_page(cell) as page:
        hand = d.skeleton.roles.get("rightMiddleProximal", "middle_01_r")
        for g, k in [(gl, k) for gl in glosses for k in frames_to_show(d, gl, strip)]:
            pose, face = pose_at(d, g, k)
            url = page.evaluate(
                """([p, f, full, hand, az, el]) => {
                    viewer.reset(); viewer.setPose(p); if (Object.keys(f).length) viewer.setMorphs(f);
                    if (full) viewer.setView("upper"); else viewer.frameJoint(hand, 0.22, az, el);
                    return document.getElementById("viewer").toDataURL("image/png");
                }""",
                [pose, face, full, hand, azimuth, elevation],
            )
            images.append((f"{g} @{k}" if strip else str(g), url))
        cells = "".join(
            f'<figure><img src="{u}"><figcaption>{html.escape(n)}</figcaption></figure>'
            for n, u in images
        )
        sheet = (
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
        rows = -(-len(images) // columns)
        page.set_viewport_size({"width": columns * (cell + 4) + 12, "height": rows * (cell + 4) + 40})
        page.set_content(sheet)
        out.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(out), full_page=True)
    return out


def notation_frames(d: Dictionary, gloss: GlossRef) -> list[int]:
    """Three frames of a sign made from notation: the start, the middle and the end of its stroke."""
    entry = d.entry(gloss)
    start, end = entry.extra.get("stroke", (0.0, entry.duration))
    return [min(entry.frames - 1, int(round(t * entry.fps))) for t in (start, (start + end) / 2, end)]


def render_notation_sheet(out: Path, d: Dictionary, glosses: list[GlossRef], cell: int) -> Path:
    """Per gloss: its name, German words, HamNoSys (SiGML names), SignWriting and three frames; two signs
    a row. Drawn on the viewer page itself, so the SignWriting fonts come from the same server."""
    with viewer_page(cell) as page:
        blocks = []
        for g in glosses:
            urls = []
            for k in notation_frames(d, g):
                pose, face = pose_at(d, g, k)
                urls.append(page.evaluate(
                    """([p, f]) => { viewer.reset(); viewer.setPose(p); if (Object.keys(f).length)
                        viewer.setMorphs(f); viewer.setView("upper");
                        return document.getElementById("viewer").toDataURL("image/png"); }""",
                    [pose, face]))
            blocks.append((g, notation_fields(d.entry(g).extra), urls))
        fsws = [n.get("signwriting", "") for _, n, _ in blocks]
        svgs = page.evaluate(
            """async (fsws) => {
                const m = await import('/node_modules/@sutton-signwriting/font-ttf/fsw/fsw.mjs');
                return fsws.map((f) => f ? m.signSvg(f) : ''); }""", fsws)
        font = "/node_modules/@sutton-signwriting/font-ttf/font/SuttonSignWriting"
        items = "".join(
            f'<div class="e"><div class="t"><b>{html.escape(str(g))}</b>'
            f'<i>{html.escape(", ".join(n.get("words", [])))}</i>'
            f'<code>{html.escape(n.get("hamnosys_names", ""))}</code></div>'
            f'<div class="sw">{svg}</div>' + "".join(f'<img src="{u}">' for u in urls) + "</div>"
            for (g, n, urls), svg in zip(blocks, svgs, strict=True)
        )
        sheet = (
            f'<style>@font-face{{font-family:"SuttonSignWritingLine";src:url("{font}Line.ttf")}}'
            f'@font-face{{font-family:"SuttonSignWritingFill";src:url("{font}Fill.ttf")}}'
            "body{margin:0;background:#fff;font:12px system-ui,sans-serif}"
            "main{display:grid;grid-template-columns:repeat(2,auto);gap:6px;padding:6px}"
            ".e{display:flex;align-items:center;gap:4px;border:1px solid #ddd;border-radius:4px;"
            "padding:3px}"
            ".t{width:190px;display:flex;flex-direction:column;gap:2px}.t b{font-size:13px}"
            ".t i{color:#666}.t code{font-size:10px;color:#333;word-break:break-word}"
            f".sw{{width:{cell - 20}px;text-align:center}}"
            f".sw svg{{max-width:{cell - 24}px;max-height:{cell - 8}px}}"
            f"img{{width:{cell}px;height:{cell}px}}p{{margin:4px 8px 8px;color:#444}}</style>"
            f"<main>{items}</main><p>{html.escape(d.name)} (synthetic, not validated by signers): gloss, "
            "German words, HamNoSys (SiGML names), SignWriting of the same entry, and the start, middle "
            "and end of the stroke on the default avatar.</p>"
        )
        rows = -(-len(blocks) // 2)
        width, height = 2 * (190 + 4 * cell + 30) + 20, rows * (cell + 14) + 60
        page.set_viewport_size({"width": width, "height": height})
        page.evaluate("(html) => { document.body.innerHTML = html; }", sheet)
        page.evaluate("() => document.fonts.ready")
        page.wait_for_timeout(300)
        out.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(out), full_page=True)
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
    ap.add_argument("--notation", type=int, default=0, metavar="N",
                    help="N random signs made from notation: gloss, HamNoSys, SignWriting, 3 frames (--seed)")
    ap.add_argument("--seed", type=int, default=16)
    args = ap.parse_args(argv)
    d = load_dictionary(args.dictionary)
    if args.notation:
        import random

        pool = [g for g in d.glosses() if "hamnosys" in d.entry(g).extra]
        picked = sorted(random.Random(args.seed).sample(pool, min(args.notation, len(pool))))
        print(render_notation_sheet(args.output, d, picked, args.cell))
        return 0
    names = args.glosses.split(",") if args.glosses else [f"fa:{x}" for x in LETTERS]
    glosses = [GlossRef.parse(n) for n in names]
    out = render_sheet(args.output, d, glosses, args.columns, args.cell, args.azimuth, args.elevation,
                       args.full, args.strip)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
