"""Close-ups of the wrists, seen from the player's hands camera, for two avatars: before | after.

    # the poses: frames of an MMS (scripts/render_arms_png.py dump), e.g. FingerAlphabet at 25 fps
    .venv/bin/python scripts/render_arms_png.py dump web/public/examples/FingerAlphabet.mms.csv \\
        140 230 455 680 -o /tmp/poses.json
    git show <an earlier commit>:assets/avatar/avatar.glb > /tmp/before.glb
    .venv/bin/python scripts/render_cuffs_png.py /tmp/poses.json --before /tmp/before.glb \\
        -o docs/img/avatar-cuffs.png [--panel 200] [--size 0.2] [--joint hand_r]

One row per avatar (the `--before` GLB on top, assets/avatar/avatar.glb below), one panel per pose:
the viewer page (web/viewer/) aimed at the joint from the hands camera's direction
(web/src/player/cameras.js), `--size` metres across. Pixels come from the viewer's `pixels()`.
"""

from __future__ import annotations

import argparse
import functools
import http.server
import json
import math
import shutil
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.avatar.png import encode_png  # noqa: E402
from scripts.render_avatar_png import _grab, _Quiet  # noqa: E402  (the viewer page's server, its pixels)

# The hands preset looks along -(-0.18, 0.12, 1): as the viewer's frameJoint azimuth and elevation.
AZIMUTH = math.degrees(math.atan2(-0.18, 1.0))
ELEVATION = math.degrees(math.asin(0.12 / math.hypot(-0.18, 0.12, 1.0)))
POSE_JS = "([p, j, s, a, e]) => { viewer.setPose(p); viewer.frameJoint(j, s, a, e); }"


def render_rows(poses: list[dict], before: Path, panel: int, size: float, joint: str) -> np.ndarray:
    from playwright.sync_api import sync_playwright

    from server.browser import launch_chromium

    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp)
        for name in ("web", "node_modules", "assets"):  # the viewer, three.js and the current avatar
            (site / name).symlink_to(ROOT / name)
        shutil.copyfile(before, site / "before.glb")
        httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=tmp))
        threading.Thread(target=httpd.serve_forever, daemon=True).start()
        rows = []
        try:
            with sync_playwright() as pw:
                browser = launch_chromium(pw)
                page = browser.new_page(viewport={"width": panel, "height": panel})
                for src in ("/before.glb", "/assets/avatar/avatar.glb"):
                    page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/web/viewer/index.html?src={src}")
                    page.evaluate("() => viewer.ready")
                    panels = []
                    for pose in poses:
                        page.evaluate(POSE_JS, [pose, joint, size, AZIMUTH, ELEVATION])
                        panels.append(_grab(page))
                    rows.append(np.concatenate(panels, axis=1))
                browser.close()
        finally:
            httpd.shutdown()
    bar = np.full((4, rows[0].shape[1], 3), 60, np.uint8)
    return np.concatenate([rows[0], bar, rows[1]])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("poses", type=Path, help="a poses file of scripts/render_arms_png.py dump")
    ap.add_argument("--before", type=Path, required=True, help="the avatar GLB of the top row")
    ap.add_argument("-o", "--output", type=Path, required=True)
    ap.add_argument("--panel", type=int, default=200, help="panel size in pixels (square)")
    ap.add_argument("--size", type=float, default=0.2, help="metres across each panel")
    ap.add_argument("--joint", default="hand_r")
    args = ap.parse_args(argv)
    poses = [entry["pose"] for entry in json.loads(args.poses.read_text())["poses"]]
    image = render_rows(poses, args.before, args.panel, args.size, args.joint)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_bytes(encode_png(image))
    print(args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
