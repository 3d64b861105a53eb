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
    p.add_argument("--chunks", type=int, default=None,
                   help="frame ranges rendered in parallel and joined (default: one per browser)")
    p.add_argument("--video-workers", type=int, default=None, metavar="N",
                   help="local browsers rendering chunks at once (default 1; ignored with --redis)")
    p.add_argument("--redis", metavar="URL", default=None,
                   help="queue the chunks on RQ workers (mms-player worker) at this Redis, e.g. redis://host:6379/0")
    p.add_argument("--work-dir", metavar="DIR", default=None,
                   help="where the job files go (with --redis: a folder the workers reach; default: temp)")
    add_plan_options(p)
    add_mirror_option(p)
    p.set_defaults(func=run, mode=None)  # None: the server infers it


def _query(args: argparse.Namespace) -> dict[str, str]:
    q = {"res-x": args.res_x, "res-y": args.res_y, "render-size-pct": args.render_size_pct, "fps": args.fps,
         "camera": args.camera, "route": args.route, "subtitles": args.subtitles, "mode": args.mode,
         "without_inflection": args.without_inflection, "ignore_gloss_duration": args.ignore_gloss_duration,
         "mirror": args.mirror, "chunks": args.chunks}
    return {k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in q.items()
            if v is not None and v is not False}


def _bar(done: int, total: int, width: int = 30) -> str:
    frac = done / total if total else 0.0
    return f"[{'#' * int(frac * width):<{width}}] {done}/{total} frames"


def run(args: argparse.Namespace) -> int:
    """Through the same job service as POST /api/video (same validation, same errors, same runners)."""
    import tempfile

    from server import close_app, create_app

    source = Path(args.file)
    data = source.read_bytes()  # OSError -> the CLI's one-line error
    out = Path(args.output)
    with tempfile.TemporaryDirectory(prefix="mms-render-", dir=args.work_dir) as work:
        config: dict[str, object] = {"work_dir": work, "video_timeout": 24 * 3600.0}
        if args.dictionary:
            config["dictionary"] = args.dictionary
        if args.redis:
            config["redis_url"] = args.redis
        if args.video_workers:
            config["video_workers"] = args.video_workers
        app = create_app(config)
        try:
            with app.app_context():
                return _render(app, data, args, out)
        finally:
            close_app(app)


def _errors(errors: list[dict]) -> None:
    for e in errors:
        keys = ("line", "row", "column", "field")
        where = ", ".join(f"{k} {e[k]}" for k in keys if e.get(k) is not None)
        print(f"error: {where + ': ' if where else ''}{e.get('message')}"
              + (f" ({e['hint']})" if e.get("hint") else ""), file=sys.stderr)


def _render(app, data: bytes, args: argparse.Namespace, out: Path) -> int:
    import shutil

    from server.api import plan_settings
    from server.errors import ApiError
    from server.inputs import Options
    from server.state import state
    from server.video.jobs import FINISHED, QueueFullError
    from server.video.routes import render_request
    from server.video.service import runner_of, start_export

    opts = Options(_query(args))
    s = state()
    try:
        settings, req, mirror = plan_settings(opts), render_request(opts), opts.flag("mirror")
        opts.raise_if_bad()
        job_id = start_export(app, s, data, settings, req, mirror)
    except ApiError as exc:
        _errors(exc.errors)
        return 2
    except QueueFullError as exc:
        print(f"error: the video queue is full ({exc})", file=sys.stderr)
        return 1
    run = runner_of(app, s)
    status, t0 = run.status(job_id), time.time()
    tty = sys.stderr.isatty()
    shown = -1
    try:
        while status["state"] not in FINISHED:
            status = run.wait(job_id, timeout=1.0, since=status)
            line = _bar(status["frames_done"], status["frames_total"])
            if tty:
                print("\r" + line, end="", file=sys.stderr, flush=True)
            elif int(status["progress"] * 10) > shown:  # a log, not a terminal: every 10 %
                shown = int(status["progress"] * 10)
                print(line, file=sys.stderr, flush=True)
    except KeyboardInterrupt:
        run.cancel(job_id)  # every chunk stops, on every worker
        print("\ncancelled", file=sys.stderr)
        return 130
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
    chunks = len(status.get("chunks") or []) or 1
    print(f"wrote {out} ({status['width']}x{status['height']}, {status['fps']} fps, "
          f"{status['frames_total']} frames in {elapsed:.1f} s, {status['route']}, "
          f"{chunks} chunk{'s' if chunks != 1 else ''}) and {vtt}", file=sys.stderr)
    return 0
