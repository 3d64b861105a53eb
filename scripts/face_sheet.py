"""Contact sheets of the non-manual face recipes on the avatar, through the viewer page (web/viewer/).

    .venv/bin/python scripts/face_sheet.py [-o docs/img/nonmanual-faces.png]
        [--small docs/img/nonmanual-faces-540x960.png] [--cell 220] [--columns 6] [--src URL]
        [--before URL]

The first sheet shows the face from the front camera for every emotion and marker of the MMS
extension at intensity 1 (converter/nonmanual/recipes.py). The second shows what a viewer of a
540 x 960 video sees: the upper-body front view rendered at 540 x 960, the face cut out at its
native pixels (and enlarged 3x without smoothing beside it, so the pixels can be counted); with
`--before URL` it compares a few expressions on two avatars (docs/img/nonmanual-faces-540x960.png
compares the avatar before and after its brows and face targets were strengthened:
`git show <commit>:assets/avatar/avatar.glb > old.glb`, then `--before /old.glb`).
"""

from __future__ import annotations

import argparse
import base64
import html
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from contact_sheet import viewer_page  # noqa: E402

from converter.avatar.png import encode_png  # noqa: E402
from converter.face import ARKIT_BLENDSHAPES  # noqa: E402
from converter.mms.nonmanual import BY_NAME, Choice  # noqa: E402
from converter.nonmanual.recipes import recipe, units_of  # noqa: E402

SMALL = (540, 960)  # the video size the face must read at
CROP = 110  # px: the face's square in a 540 x 960 upper-body frame
ZOOM = 0.62  # of the viewer's face view (neck to above the head) that a cell shows
BEFORE_AFTER = ("neutral", "sad", "surprised", "brows=raise", "brows=furrow", "mouth=tongue")


def expressions() -> list[tuple[str, str, dict[str, float]]]:
    """(label, action units, ARKit weights) of neutral, every emotion and every marker."""
    out = []
    for channel in ("emotion", "brows", "eyes", "mouth"):
        spec = BY_NAME[channel]
        assert isinstance(spec, Choice)
        for value in spec.values:
            w = recipe(channel, value)
            aus = "+".join(f"{au}" for au in sorted(units_of(channel, value))) or "-"
            label = value if channel == "emotion" else f"{channel}={value}"
            out.append((label, f"AU {aus}", {ARKIT_BLENDSHAPES[i]: float(w[i]) for i in np.flatnonzero(w)}))
    return out


def _pixels(page) -> np.ndarray:
    got = page.evaluate("() => viewer.pixels()")
    rgba = np.frombuffer(base64.b64decode(got["rgba"]), dtype=np.uint8)
    return rgba.reshape(got["height"], got["width"], 4)[..., :3]


def render(cell: int, columns: int, out: Path, small: Path, src: str | None = None,
           before: str | None = None) -> None:
    """The close-up sheet (`out`) and the 540 x 960 sheet (`small`): every expression, or with
    `before` (another avatar GLB's URL) the expressions of BEFORE_AFTER on both avatars, one row each."""
    items = expressions()
    big = int(cell / ZOOM)  # the face view, of which the middle ZOOM is kept: the face fills the cell
    with viewer_page(big) as page:
        base = page.url.split("?")[0] + "?view=face"
        _open(page, base, src)
        faces = []
        for label, aus, weights in items:
            _show(page, weights, "face")
            y0, x0 = int(big * 0.25), (big - cell) // 2
            face = _pixels(page)[y0 : y0 + cell, x0 : x0 + cell]
            url = "data:image/png;base64," + base64.b64encode(encode_png(face)).decode()
            faces.append((label, aus, url))
        note = "Front camera, intensity 1 (converter/nonmanual/recipes.py)."
        _sheet(page, faces, columns, cell, out, note)
        page.set_viewport_size({"width": SMALL[0], "height": SMALL[1]})
        _open(page, base, src)  # a fresh page: the viewer sizes its canvas when it loads
        if before is None:
            sheet = _small_sheet([_small(page, w) for _, _, w in items], columns)
        else:
            chosen = [w for label, _, w in items if label in BEFORE_AFTER]
            after = [_small(page, w) for w in chosen]
            _open(page, base, before)
            sheet = _small_sheet([_small(page, w) for w in chosen] + after, len(chosen))
        small.parent.mkdir(parents=True, exist_ok=True)
        small.write_bytes(encode_png(sheet))


def _open(page, base: str, src: str | None) -> None:
    page.goto(base + (f"&src={src}" if src else ""))
    page.evaluate("() => viewer.ready")
    page.evaluate("() => { document.getElementById('status').style.display = 'none'; }")


def _show(page, weights: dict[str, float], view: str) -> None:
    page.evaluate("([w, v]) => { viewer.reset(); if (Object.keys(w).length) viewer.setMorphs(w); "
                  "viewer.setView(v); }", [weights, view])


def _small(page, weights: dict[str, float]) -> np.ndarray:
    """The face as a 540 x 960 upper-body frame shows it (native pixels)."""
    _show(page, weights, "upper")
    return _crop(_pixels(page), page.evaluate("() => viewer.project('head')"))


def _crop(image: np.ndarray, head: dict) -> np.ndarray:
    """The face's square around the head joint (a little above it), at native pixels."""
    cx, cy = int(round(head["x"])), int(round(head["y"] - 0.1 * CROP))
    y0, x0 = max(cy - CROP // 2, 0), max(cx - CROP // 2, 0)
    return image[y0 : y0 + CROP, x0 : x0 + CROP]


def _small_sheet(crops: list[np.ndarray], columns: int) -> np.ndarray:
    """Each crop at 1:1 next to the same enlarged 3x (nearest), in a grid on white."""
    pad = 6
    tile_w, tile_h = CROP * 4 + 3 * pad, CROP * 3 + 2 * pad
    rows = -(-len(crops) // columns)
    sheet = np.full((rows * tile_h + pad, columns * tile_w + pad, 3), 255, np.uint8)
    for k, c in enumerate(crops):
        y, x = pad + (k // columns) * tile_h, pad + (k % columns) * tile_w
        sheet[y : y + c.shape[0], x : x + c.shape[1]] = c
        big = np.repeat(np.repeat(c, 3, axis=0), 3, axis=1)
        sheet[y : y + big.shape[0], x + CROP + pad : x + CROP + pad + big.shape[1]] = big
    return sheet


def _sheet(page, faces: list[tuple[str, str, str]], columns: int, cell: int, out: Path, note: str) -> None:
    cells = "".join(f'<figure><img src="{u}"><figcaption>{html.escape(n)}<small>{html.escape(a)}</small>'
                    "</figcaption></figure>" for n, a, u in faces)
    page.set_content(
        "<style>body{margin:0;background:#fff;font:600 14px system-ui,sans-serif}"
        f"main{{display:grid;grid-template-columns:repeat({columns},{cell}px);gap:4px;padding:6px}}"
        "figure{margin:0;position:relative}img{display:block;width:100%}"
        "figcaption{position:absolute;left:5px;top:4px;color:#fff;background:#0009;padding:1px 5px;"
        "border-radius:3px}small{display:block;font-weight:400;font-size:11px}"
        "p{margin:4px 8px 8px;font-weight:400;font-size:12px;color:#444}</style>"
        f"<main>{cells}</main><p>{html.escape(note)}</p>")
    rows = -(-len(faces) // columns)
    page.set_viewport_size({"width": columns * (cell + 4) + 12, "height": rows * (cell + 4) + 40})
    out.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(out), full_page=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "img" / "nonmanual-faces.png")
    ap.add_argument("--small", type=Path, default=ROOT / "docs" / "img" / "nonmanual-faces-540x960.png")
    ap.add_argument("--cell", type=int, default=220)
    ap.add_argument("--columns", type=int, default=6)
    ap.add_argument("--src", default=None, help="avatar GLB URL relative to the repository root")
    ap.add_argument("--before", default=None, metavar="URL",
                    help="another avatar GLB (URL relative to the repository root): the small sheet compares "
                    "a few expressions on it (top row) and on --src (bottom row)")
    args = ap.parse_args(argv)
    render(args.cell, args.columns, args.output, args.small, args.src, args.before)
    print(args.output, args.small)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
