"""Video export speed, end to end through the job runners, on the real render page (the avatar).

stages: one export, one chunk, at 540x960 and 1080x1920 on both routes, and where its time went:
  load (page + avatar + GLB), draw (WebGL), compose (copying the picture out of WebGL), encode
  (frames handed to the encoder; on ffmpeg also PNG readback), mux (finishing the file).
scale: a 10 s MMS at 540x960: wall time with 1 and 2 browsers (embedded runner, --video-workers)
  and 1 and 2 RQ workers (real redis-server and `mms-player worker` processes), 1/2/4 chunks each;
  the join (concat, -c copy) and the per-chunk figures the extrapolation uses.
Run: .venv/bin/python bench/bench_video.py [--part stages|scale|all] [--fps 30]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from server import close_app, create_app  # noqa: E402
from server.api import plan_settings  # noqa: E402
from server.inputs import Options  # noqa: E402
from server.video.jobs import InProcessRunner  # noqa: E402
from server.video.service import prepare_export  # noqa: E402
from server.video.spec import RenderRequest  # noqa: E402

# 10.0 s of signing from the demo dictionary (5 signs of 1.8 s, 0.2 s transitions).
MMS_10S = b"maingloss,duration,transition\n" + b"".join(
    f"{g},1.8,0.2\n".encode() for g in ("INDEX", "NICHT", "INDEX", "NICHT", "INDEX"))
MMS_SHORT = b"maingloss,duration,transition\nINDEX,0.8,0.2\nNICHT,0.8,0.2\n"  # 2.0 s
FINISHED = ("done", "failed", "cancelled")


def request_for(app, mms: bytes, w: int, h: int, fps: int, route: str = "auto", chunks: int = 0,
                measure: bool = False) -> RenderRequest:
    s = app.extensions["mms_player"]
    template = RenderRequest(animation=b"", duration=0.0, width=w, height=h, fps=fps, route=route,
                             chunks=chunks, options={"measure": True} if measure else {})
    return prepare_export(s, mms, plan_settings(Options({})), template)


def run(runner, request: RenderRequest) -> tuple[dict, float]:
    t0 = time.perf_counter()
    job_id = runner.submit(request)
    status = runner.status(job_id)
    while status["state"] not in FINISHED:
        status = runner.wait(job_id, timeout=1.0, since=status)
    wall = time.perf_counter() - t0
    if status["state"] != "done":
        raise SystemExit(f"export {status['state']}: {status.get('error')}")
    return status, wall


def stages(app, work: Path, fps: int) -> None:
    print(f"\n## stages: 2.0 s MMS at {fps} fps, one chunk, embedded runner (seconds per export)")
    print(f"{'size':>10} {'route':>9} {'frames':>6} {'wall':>6} {'fps':>5} {'load':>5} {'draw':>6} "
          f"{'compose':>7} {'encode':>6} {'mux':>5}   (ffmpeg: encode = PNG readback + hand-off, "
          "then waiting for ffmpeg)")
    runner = InProcessRunner(app, work / "stages", workers=1)
    try:
        for w, h in ((540, 960), (1080, 1920)):
            for route in ("webcodecs", "ffmpeg"):
                status, wall = run(runner, request_for(app, MMS_SHORT, w, h, fps, route, 1, measure=True))
                t = status["timings"]
                n = status["frames_total"]
                encode = t.get("encode", 0) + (t.get("render", 0) - t.get("draw", 0) - t.get("compose", 0)
                                               if route == "ffmpeg" else 0.0)
                print(f"{w}x{h:<5} {route:>9} {n:6d} {wall:6.1f} {n / wall:5.1f} {t.get('load', 0):5.1f} "
                      f"{t.get('draw', 0):6.1f} {t.get('compose', 0):7.1f} {encode:6.1f} "
                      f"{t.get('mux', 0):5.2f}")
    finally:
        runner.close()


def scale(app, work: Path, fps: int) -> None:
    from pages.video_queue import Worker, redis_server, redis_server_exe

    from server.video.rq_runner import RqRunner

    print(f"\n## scale: 10.0 s MMS, 540x960 at {fps} fps ({math.ceil(10 * fps)} frames), webcodecs")
    print(f"{'runner':>9} {'browsers':>8} {'chunks':>6} {'wall s':>7} {'fps':>5} {'load/chunk':>10} "
          f"{'render fps/chunk':>16} {'join s':>6}")
    rows = []

    def report(kind: str, browsers: int, chunks: int, status: dict, wall: float) -> None:
        t = status["timings"]
        n = status["frames_total"]
        per_chunk_render = sum(t.get(k, 0.0) for k in ("draw", "compose", "encode", "mux")) / chunks
        row = {"kind": kind, "browsers": browsers, "chunks": chunks, "wall": wall, "frames": n,
               "load": t.get("load", 0.0) / chunks, "rate": (n / chunks) / max(per_chunk_render, 1e-9),
               "join": t.get("join", 0.0)}
        rows.append(row)
        print(f"{kind:>9} {browsers:8d} {chunks:6d} {wall:7.1f} {n / wall:5.1f} {row['load']:10.1f} "
              f"{row['rate']:16.1f} {row['join']:6.2f}", flush=True)

    for browsers in (1, 2):
        runner = InProcessRunner(app, work / f"embedded-{browsers}", workers=browsers)
        try:
            run(runner, request_for(app, MMS_SHORT, 540, 960, fps, "webcodecs", browsers))  # warm them all
            for chunks in ((1,) if browsers == 1 else (1, 2, 4)):
                status, wall = run(runner, request_for(app, MMS_10S, 540, 960, fps, "webcodecs", chunks))
                report("embedded", browsers, chunks, status, wall)
        finally:
            runner.close()

    if redis_server_exe() is None:
        print("(no redis-server: the RQ rows are skipped)")
    else:
        shared = work / "queue"
        shared.mkdir()
        with redis_server(work) as url:
            runner = RqRunner(url, shared, timeout=3600)
            workers = []
            try:
                for browsers in (1, 2):
                    workers.append(Worker(url, shared, f"bench{browsers}", work / f"w{browsers}.log",
                                          abandon_after=60, render_page=None))
                    run(runner, request_for(app, MMS_SHORT, 540, 960, fps, "webcodecs", browsers))  # warm
                    for chunks in ((1,) if browsers == 1 else (1, 2, 4)):
                        request = request_for(app, MMS_10S, 540, 960, fps, "webcodecs", chunks)
                        status, wall = run(runner, request)
                        report("rq", browsers, chunks, status, wall)
            finally:
                for w in workers:
                    w.stop()
                runner.close()

    one = next(r for r in rows if r["browsers"] == 1)
    best = min((r for r in rows if r["browsers"] == 2), key=lambda r: r["wall"])
    print(f"\nspeed-up with 2 browsers on 2 cores: {one['wall'] / best['wall']:.2f}x "
          f"({best['kind']}, {best['chunks']} chunks)")
    # One SwiftShader browser already spreads its rasterising over both cores, so the rate per core
    # is what two busy browsers give together, halved.
    per_core = best["frames"] / best["wall"] / 2
    load = sum(r["load"] for r in rows if r["chunks"] > 1) / max(1, sum(r["chunks"] > 1 for r in rows))
    join = max(r["join"] for r in rows)
    frames = one["frames"]
    print(f"per chunk: page load {load:.2f} s (page reused), {one['rate']:.1f} frames/s for one browser "
          f"alone, {per_core:.1f} frames/s per core with every core busy; join <= {join:.2f} s")
    # 16 browsers either way: one 16-core machine, or 8 machines x 2 cores (RQ workers); the second
    # adds only Redis round trips and moving segments over the shared folder, the first shares one
    # memory bus. Each browser pays its first page load (~3-4 s) once.
    t = load + frames / (16 * per_core) + join
    hour = (load + 3600 * fps / (16 * per_core) + join * 60) / 60
    print(f"extrapolated, 16 browsers (one 16-core machine, or 8 machines x 2 cores): {t:.1f} s for these "
          f"{frames} frames ({one['wall'] / t:.1f}x one browser here); an hour of video at {fps} fps in "
          f"about {hour:.0f} min")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("stages", "scale", "all"), default="all")
    ap.add_argument("--fps", type=int, default=30)
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="mms-bench-video-"))
    app = create_app({"work_dir": str(work / "app"), "video_timeout": 3600.0})
    try:
        print("video export on the real render page (Chromium, SwiftShader software WebGL), "
              "2-core machine shared with other jobs")
        if args.part in ("stages", "all"):
            stages(app, work, args.fps)
        if args.part in ("scale", "all"):
            scale(app, work, args.fps)
    finally:
        close_app(app)
    return 0


if __name__ == "__main__":
    sys.exit(main())
