"""Video export speed: frames per second of both routes (in-page WebCodecs, PNG frames -> ffmpeg) at
540x960 and 1080x1920, beside the render page's own pure-render frame rate (seek only, no capture).

Page loading (avatar, realisation) is timed apart: the figures are the frame loop alone.
Run: .venv/bin/python bench/bench_video.py [--frames 60] [--page real|test] [--sizes 540x960,1080x1920]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server import close_app, create_app  # noqa: E402
from server.video.browsers import BrowserSession  # noqa: E402
from server.video.capture import _encode_in_page, _encode_with_ffmpeg, open_render_page  # noqa: E402
from server.video.spec import RenderRequest  # noqa: E402

MMS = (ROOT.parent / "shared" / "mms-examples" / "HandReloc-INDEX-X9.mms.csv")
FALLBACK_MMS = "maingloss,duration,transition\nINDEX,1.5,0.3\nNICHT,1.5,0.3\nINDEX,1.5,0.3\n"
PURE_RENDER = """async ([n, fps]) => {
  const r = window.mmsRender; const t0 = performance.now();
  for (let k = 0; k < n; k++) await r.seek(k / fps);
  r.canvas.getContext('2d').getImageData(0, 0, 1, 1);  // wait for the last frame's pixels
  return (performance.now() - t0) / 1000; }"""


def measure(session, app, mms: str, width: int, height: int, fps: int, frames: int) -> dict[str, float]:
    out = {}
    request = RenderRequest(mms=mms, width=width, height=height, fps=fps, options={"fps": str(fps)})
    t0 = time.perf_counter()
    page, _info = open_render_page(session.browser(), app, request)
    out["load s"] = time.perf_counter() - t0
    page.evaluate(PURE_RENDER, [min(10, frames), fps])  # warm-up: shaders, caches
    out["pure render fps"] = frames / page.evaluate(PURE_RENDER, [frames, fps])
    with tempfile.TemporaryDirectory() as tmp:
        for route, encode in (("webcodecs", _encode_in_page), ("ffmpeg", _encode_with_ffmpeg)):
            t0 = time.perf_counter()
            encode(page, request, frames, Path(tmp) / f"{route}.mp4", lambda d, n: True)
            out[f"{route} fps"] = frames / (time.perf_counter() - t0)
            out[f"{route} MB"] = (Path(tmp) / f"{route}.mp4").stat().st_size / 1e6
    page.close()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--fps", type=int, default=60)
    ap.add_argument("--page", choices=("real", "test"), default="real",
                    help="real: web/dist/render.html (the avatar); test: tests/pages/video_render.html (2D)")
    ap.add_argument("--sizes", default="540x960,1080x1920")
    args = ap.parse_args()
    config = {"work_dir": tempfile.mkdtemp(prefix="mms-bench-video-")}
    if args.page == "test":
        config["render_page"] = str(ROOT / "tests" / "pages" / "video_render.html")
    mms = MMS.read_text() if MMS.is_file() else FALLBACK_MMS
    app = create_app(config)
    session = BrowserSession()
    try:
        print(f"video export, {args.page} page, {args.frames} frames at {args.fps} fps, 2 cores, SwiftShader")
        print(f"{'size':>10} {'load s':>7} {'pure render':>12} {'webcodecs':>10} {'ffmpeg':>8} "
              f"{'wc MB':>6} {'ff MB':>6}   (frames per second)")
        for size in args.sizes.split(","):
            w, h = (int(v) for v in size.lower().split("x"))
            r = measure(session, app, mms, w, h, args.fps, args.frames)
            print(f"{size:>10} {r['load s']:7.2f} {r['pure render fps']:12.1f} {r['webcodecs fps']:10.1f} "
                  f"{r['ffmpeg fps']:8.1f} {r['webcodecs MB']:6.2f} {r['ffmpeg MB']:6.2f}")
    finally:
        session.close()
        close_app(app)
    return 0


if __name__ == "__main__":
    sys.exit(main())
