"""Pictures of the arms and hands at chosen frames of an MMS, front and side, in headless Chromium.

    # 1. the poses, with whatever engine is on the Python path (run it once per version to compare,
    #    e.g. PYTHONPATH=<a checkout of an earlier commit> for "before")
    .venv/bin/python scripts/render_arms_png.py dump EXAMPLE.mms.csv FRAME [FRAME...] -o poses.json
    # 2. one picture: a row of panels (front | side) per poses file, in the given order
    .venv/bin/python scripts/render_arms_png.py sheet before.json after.json -o docs/img/x.png
        [--panel 320x400] [--size 0.9] [--joint spine_03] [--elevation 5]

The poses are the demo dictionary's (on the avatar's skeleton) local joint rotations at each frame;
the viewer page (web/viewer/) draws them; `--joint`/`--size` frame the camera on that joint (metres of
view), front from +Z and side from the signer's right. Pixels come from the viewer's `pixels()` and
are written with converter.avatar.png; a dark bar under each row separates the versions.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import json
import sys
import threading
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.append(str(ROOT))  # after PYTHONPATH: `dump` may run another version of the engine

from converter.avatar.png import encode_png  # noqa: E402
from scripts.render_avatar_png import _grab, _Quiet  # noqa: E402  (the viewer page's server, its pixels)


def dump(mms: Path, frames: list[int], out: Path) -> None:
    from converter.dictionary import load_dictionary
    from converter.pipeline import check
    from converter.realize import realize
    from converter.timeline.planner import PlanOptions

    demo = load_dictionary()
    result = check(mms, demo, PlanOptions())
    if not result.ok:
        raise SystemExit(f"{mms}: {[str(e) for e in result.errors]}")
    motion = realize(result.plan, demo).motion
    names = motion.skeleton.names
    poses = []
    for f in frames:
        if not 0 <= f < motion.frames:
            raise SystemExit(f"frame {f} is outside 0..{motion.frames - 1}")
        poses.append({"frame": f, "pose": {n: [round(float(x), 6) for x in motion.rotations[f, j]]
                                           for j, n in enumerate(names)}})
    out.write_text(json.dumps({"mms": mms.name, "poses": poses}))
    print(out)


def sheet(files: list[Path], out: Path, panel: tuple[int, int], joint: str, size: float, elevation: float
          ) -> None:
    from playwright.sync_api import sync_playwright

    from server.browser import launch_chromium

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(ROOT)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    rows = []
    try:
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": panel[0], "height": panel[1]})
            page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html?view=upper")
            page.evaluate("() => viewer.ready")
            for f in files:
                panels = []
                for entry in json.loads(f.read_text())["poses"]:
                    page.evaluate("(p) => viewer.setPose(p)", entry["pose"])
                    for azimuth in (0, -90):  # front, then side from the signer's right
                        page.evaluate("([j, s, a, e]) => viewer.frameJoint(j, s, a, e)",
                                      [joint, size, azimuth, elevation])
                        panels.append(_grab(page))
                row = np.concatenate(panels, axis=1)
                rows.append(np.concatenate([row, np.full((6, row.shape[1], 3), 60, np.uint8)]))
            browser.close()
    finally:
        httpd.shutdown()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(encode_png(np.concatenate(rows)[:-6]))
    print(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump", help="poses of an MMS at some frames, as JSON")
    d.add_argument("mms", type=Path)
    d.add_argument("frames", type=int, nargs="+")
    d.add_argument("-o", "--output", type=Path, required=True)
    s = sub.add_parser("sheet", help="render poses files, one row each: front | side per frame")
    s.add_argument("poses", type=Path, nargs="+")
    s.add_argument("-o", "--output", type=Path, required=True)
    s.add_argument("--panel", default="320x400")
    s.add_argument("--joint", default="spine_03")
    s.add_argument("--size", type=float, default=0.9)
    s.add_argument("--elevation", type=float, default=5.0)
    args = ap.parse_args(argv)
    if args.cmd == "dump":
        dump(args.mms, args.frames, args.output)
        return 0
    try:
        w, h = (int(v) for v in args.panel.lower().split("x"))
    except ValueError:
        ap.error(f"--panel must look like 320x400, got {args.panel!r}")
    sheet(args.poses, args.output, (w, h), args.joint, args.size, args.elevation)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
