"""Contact sheet of recorded letters: the avatar (front view, on the right hand) beside the 2D landmark
skeleton of the same recording frame, so one sees at a glance that they agree.

    .venv/bin/python scripts/pose_contact_sheet.py [-o docs/img/fingerspelling-recorded.png]
        [--dictionary assets/dictionary/fingerspelling-gsg] [--columns 6] [--cell 170]

Each letter shows its held frame: the recording frame in the middle half of the clip where the hand
landmarks move least. The caption gives the letter, the recording frame and that frame's hand-joint
error (converter/pose/fidelity.py). Needs the spoken-to-signed wheel (cached or pip-downloaded).
"""

from __future__ import annotations

import argparse
import html
import sys
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from contact_sheet import pose_at, viewer_page  # noqa: E402

from converter.dictionary import load_dictionary  # noqa: E402
from converter.dictionary.fingerspelling import wheel_path  # noqa: E402
from converter.dictionary.load import FINGERSPELLING_GSG  # noqa: E402
from converter.pose import landmarks as lm  # noqa: E402
from converter.pose.fidelity import clip_fidelity, segment_reference  # noqa: E402
from converter.pose.format import parse_pose  # noqa: E402
from converter.pose.hand import parent_points  # noqa: E402


def held_frame(points: np.ndarray) -> int:
    """The frame of the middle half where the hand points (T, 21, 2) move least."""
    T = len(points)
    size = np.linalg.norm(points[:, 9] - points[:, 0], axis=-1).mean()
    rel = points - points[:, :1]
    motion = np.r_[np.inf, np.linalg.norm(np.diff(rel, axis=0), axis=-1).mean(1) / size]
    lo, hi = T // 4, max(T // 4 + 1, 3 * T // 4)
    return int(lo + np.argmin(motion[lo:hi]))


def landmark_svg(hand: np.ndarray, elbow: np.ndarray, size: int) -> str:
    """The 21 hand points and the forearm (elbow to wrist) as an SVG, image axes, framed on the hand."""
    centre = hand[9]
    span = 2.2 * np.linalg.norm(hand[9] - hand[0]) + 1e-9
    def tr(p: np.ndarray) -> np.ndarray:
        return (p - centre) / span * size + size / 2
    q = tr(hand)
    out = [f'<svg width="{size}" height="{size}" viewBox="0 0 {size} {size}" style="background:#f4f4f4">']
    e = tr(elbow)
    out.append(f'<line x1="{e[0]:.1f}" y1="{e[1]:.1f}" x2="{q[0, 0]:.1f}" y2="{q[0, 1]:.1f}" '
               'stroke="#999" stroke-width="5"/>')
    colours = ["#c0392b", "#d35400", "#27ae60", "#2980b9", "#8e44ad"]
    for i, p in enumerate(parent_points()):
        if p >= 0:
            c = colours[(i - 1) // 4]
            out.append(f'<line x1="{q[p, 0]:.1f}" y1="{q[p, 1]:.1f}" x2="{q[i, 0]:.1f}" y2="{q[i, 1]:.1f}" '
                       f'stroke="{c}" stroke-width="2.5" stroke-linecap="round"/>')
    for x, y in q:
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2.6" fill="#222"/>')
    out.append("</svg>")
    return "".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path,
                    default=ROOT / "docs" / "img" / "fingerspelling-recorded.png")
    ap.add_argument("--dictionary", type=Path, default=FINGERSPELLING_GSG)
    ap.add_argument("--columns", type=int, default=6, help="letters per row")
    ap.add_argument("--cell", type=int, default=170, help="pixels per picture")
    args = ap.parse_args(argv)
    d = load_dictionary(args.dictionary)
    with zipfile.ZipFile(wheel_path()) as z:
        rec = {e.gloss: parse_pose(z.read(e.source.file), e.source.file) for e in d.entries()}
    ref = segment_reference(list(rec.values()))
    requests, cells = [], []
    for g, pose in rec.items():
        hand = pose.components[lm.HANDS["right"]].data[..., :2]
        k = held_frame(hand)
        f = clip_fidelity(d.clip(g), pose, ref)
        clip_frame = min(d.entry(g).frames - 1, int(round(k / pose.fps * d.entry(g).fps)))
        requests.append((g, clip_frame))
        elbow = pose.components[lm.POSE].data[k, lm.ELBOW["right"], :2]
        cells.append((f"{g} frame {k}: {f.hand_error[k]:.3f}", landmark_svg(hand[k], elbow, args.cell)))

    with viewer_page(args.cell) as page:
        hand = d.skeleton.roles.get("rightMiddleProximal", "middle_01_r")
        urls = []
        for g, k in requests:  # the front view (azimuth 0), as the recording's camera saw the hand
            pose, face = pose_at(d, g, k)
            urls.append(page.evaluate(
                """([p, f, hand]) => {
                    viewer.reset(); viewer.setPose(p); if (Object.keys(f).length) viewer.setMorphs(f);
                    viewer.frameJoint(hand, 0.22, 0, 0);
                    return document.getElementById("viewer").toDataURL("image/png");
                }""", [pose, face, hand]))
        figs = "".join(
            f'<figure><div class="pair"><img src="{u}" width="{args.cell}"><span>{svg}</span></div>'
            f"<figcaption>{html.escape(cap)}</figcaption></figure>"
            for u, (cap, svg) in zip(urls, cells, strict=True))
        text = (
            "<style>body{margin:0;background:#fff;font:600 13px system-ui,sans-serif}"
            f"main{{display:grid;grid-template-columns:repeat({args.columns},{2 * args.cell + 4}px);"
            "gap:6px;padding:6px}figure{margin:0}.pair{display:flex;gap:4px}img{display:block}"
            "figcaption{font-size:12px;margin:2px 0 0 2px}"
            "p{margin:4px 8px 8px;font-weight:400;font-size:12px;color:#444}</style>"
            f"<main>{figs}</main><p>{html.escape(d.name)} (recorded): each letter's held frame on the "
            "default avatar (front view, left) beside the recording's 2D hand landmarks of the same frame "
            "(right; grey: forearm). Caption: recording frame and hand-joint error / hand size.</p>")
        rows = -(-len(urls) // args.columns)
        page.set_viewport_size({"width": args.columns * (2 * args.cell + 10) + 12,
                                "height": rows * (args.cell + 30) + 50})
        page.set_content(text)
        png = page.screenshot(full_page=True)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_bytes(png)
    print(args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
