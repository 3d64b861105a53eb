"""`mms-player render FILE -o OUT.mp4`: an MMS as an MP4 video, rendered by the web player in Chromium."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .options import add_mirror_option, add_plan_options


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="render an MMS as an MP4 video (headless Chromium)",
                       description="Render an MMS to H.264 MP4 (and WebVTT subtitles beside it).")
    p.add_argument("file", metavar="FILE", help="the MMS (.mms.csv)")
    p.add_argument("-o", "--output", metavar="OUT.mp4", required=True, help="the MP4 to write")
    p.add_argument("--res-x", type=int, default=1080, help="width in pixels (default 1080)")
    p.add_argument("--res-y", type=int, default=1920, help="height in pixels (default 1920)")
    p.add_argument("--render-size-pct", type=float, default=100.0, help="scale of res-x/res-y, percent")
    p.add_argument("--fps", type=int, default=60, help="frames per second (default 60)")
    p.add_argument("--subtitles", action="store_true", help="burn the current gloss into the video")
    p.add_argument("--camera", default="front", help="camera preset: front, three-quarter, side, hands")
    p.add_argument("--route", choices=("webcodecs", "ffmpeg", "auto"), default="auto",
                   help="encoder: in-page WebCodecs or ffmpeg/libx264 (default: the faster, webcodecs)")
    add_plan_options(p)
    add_mirror_option(p)
    p.set_defaults(func=run, mode=None)  # None: the server infers it


def _query(args: argparse.Namespace) -> dict[str, str]:
    q = {"res-x": args.res_x, "res-y": args.res_y, "render-size-pct": args.render_size_pct, "fps": args.fps,
         "camera": args.camera, "route": args.route, "subtitles": args.subtitles, "mode": args.mode,
         "without_inflection": args.without_inflection, "ignore_gloss_duration": args.ignore_gloss_duration,
         "mirror": args.mirror}
    return {k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in q.items()
            if v is not None and v is not False}


def _bar(done: int, total: int, width: int = 30) -> str:
    frac = done / total if total else 0.0
    return f"[{'#' * int(frac * width):<{width}}] {done}/{total} frames"


def run(args: argparse.Namespace) -> int:
    """Goes through the app's own /api/video, in-process, so the CLI and the server validate alike."""
    import tempfile

    from server import close_app, create_app

    source = Path(args.file)
    data = source.read_bytes()  # OSError -> the CLI's one-line error
    out = Path(args.output)
    with tempfile.TemporaryDirectory(prefix="mms-render-") as work:
        config = {"work_dir": work, "video_timeout": 24 * 3600.0}
        if args.dictionary:
            config["dictionary"] = args.dictionary
        app = create_app(config)
        try:
            return _render(app, data, args, out)
        finally:
            close_app(app)


def _render(app, data: bytes, args: argparse.Namespace, out: Path) -> int:
    import shutil

    from server.video.routes import runner

    client = app.test_client()
    resp = client.post("/api/video", query_string=_query(args), data=data, content_type="text/csv")
    body = resp.get_json(silent=True) or {}
    if resp.status_code != 202:
        for e in body.get("errors", []):
            keys = ("line", "row", "column", "field")
            where = ", ".join(f"{k} {e[k]}" for k in keys if e.get(k) is not None)
            print(f"error: {where + ': ' if where else ''}{e.get('message')}"
                  + (f" ({e['hint']})" if e.get("hint") else ""), file=sys.stderr)
        return 2
    job_id = body["id"]
    with app.app_context():
        run = runner()
    status, t0 = body, time.time()
    tty = sys.stderr.isatty()
    shown = -1
    while status["state"] not in ("done", "failed", "cancelled"):
        status = run.wait(job_id, timeout=1.0, since=status)
        line = _bar(status["frames_done"], status["frames_total"])
        if tty:
            print("\r" + line, end="", file=sys.stderr, flush=True)
        elif int(status["progress"] * 10) > shown:  # a log, not a terminal: every 10 %
            shown = int(status["progress"] * 10)
            print(line, file=sys.stderr, flush=True)
    if tty:
        print(file=sys.stderr)
    if status["state"] != "done":
        print(f"error: the export {status['state']}: {status.get('error')}", file=sys.stderr)
        return 1
    out.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run.file(job_id, "mp4"), out)
    vtt = out.with_suffix(".vtt")
    shutil.copyfile(run.file(job_id, "vtt"), vtt)
    elapsed = time.time() - t0
    print(f"wrote {out} ({status['width']}x{status['height']}, {status['fps']} fps, "
          f"{status['frames_total']} frames in {elapsed:.1f} s, {status['route']}) and {vtt}",
          file=sys.stderr)
    return 0
