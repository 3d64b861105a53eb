"""What an RQ worker runs for a video export: one chunk (a frame range into a segment), and, when
the last segment is in place, the join. Runs in `mms-player worker` (server/video/rq_worker.py),
which owns one app (for the render page's requests) and one reusable Chromium for all its jobs.

Failures: a browser crash raises, so RQ retries the chunk (Retry(max=video_retries)), and a worker
killed mid-chunk leaves it in RQ's StartedJobRegistry until its heartbeat expires, when RQ's
abandoned-job handling re-queues it. A page error, a timeout or a cancel ends the export for
every chunk (its record's final state; running chunks stop at their next progress report).
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path

from . import rq_store as store
from .browsers import BrowserSession
from .capture import BrowserCrashError, CancelledError, RenderError
from .jobs import CANCELLED, DONE, FAILED, write_vtt
from .segments import frames_in, join_segments, render_segment

log = logging.getLogger(__name__)


@dataclass
class WorkerContext:
    app: object  # a Flask app: the render page and its assets are answered from it
    session: BrowserSession
    work_dir: Path | None  # the worker's view of the shared folder; None: the one the export names


_context: WorkerContext | None = None


def set_context(ctx: WorkerContext | None) -> None:
    global _context
    _context = ctx


def context() -> WorkerContext:
    """The worker's app and browser; made on first use when the worker is a plain `rq worker`."""
    global _context
    if _context is None:
        from server import create_app

        _context = WorkerContext(create_app({"redis_url": os.environ.get("MMS_PLAYER_REDIS_URL", "redis://")}),
                                 BrowserSession(), None)
    return _context


def _redis():
    from rq import get_current_job

    return get_current_job().connection


def render_chunk(export_id: str, index: int) -> str:
    """Render chunk `index` of the export into its segment; join when it was the last one."""
    r = _redis()
    ctx = context()
    rec = store.record(r, export_id)
    if rec is None or store.stopped(r, export_id):
        return "stopped"
    work = ctx.work_dir or Path(rec["work_dir"])
    start, end = json.loads(rec["chunks"])[index]
    with r.pipeline() as p:
        p.hsetnx(store.key(export_id), "started", time.time())
        p.hincrby(store.key(export_id, "attempts"), index, 1)
        p.hset(store.key(export_id, "done"), index, 0)  # a retry starts the chunk over
        p.execute()
    out = store.segment_path(work, export_id, index)
    out.parent.mkdir(parents=True, exist_ok=True)
    if frames_in(out) != end - start:  # else a retry after the join was cut short: the segment is whole
        rec = store.record(r, export_id) or rec
        deadline = float(rec["started"]) + float(rec["timeout"])
        request = store.request_of(r, rec, export_id)

        def progress(done: int, _total: int) -> bool:
            r.hset(store.key(export_id, "done"), index, done)
            return not store.stopped(r, export_id) and time.time() < deadline

        try:
            outcome = render_segment(ctx.session, ctx.app, request, start, end, out, deadline, progress)
        except BrowserCrashError:
            ctx.session.discard()
            if time.time() >= deadline:
                _fail(r, work, export_id, f"the export took longer than {float(rec['timeout']):g} s "
                                          "(the page stopped responding)")
                return "failed"
            raise  # RQ retries the chunk alone
        except CancelledError:
            if not store.stopped(r, export_id):
                _fail(r, work, export_id, f"the export took longer than {float(rec['timeout']):g} s")
            else:
                store.remove_files(work, export_id, outputs=False)
            return "stopped"
        except RenderError as exc:
            _fail(r, work, export_id, str(exc))
            return "failed"
        r.hset(store.key(export_id, "seconds"), index, json.dumps(outcome.seconds))
        r.hset(store.key(export_id), "route", outcome.route)
    r.hset(store.key(export_id, "done"), index, end - start)
    if store.stopped(r, export_id):  # cancelled or failed while this chunk rendered
        store.remove_files(work, export_id, outputs=False)
        return "stopped"
    with r.pipeline() as p:  # atomically: the chunk that completes the set joins
        p.sadd(store.key(export_id, "joined"), index)
        p.scard(store.key(export_id, "joined"))
        _, joined = p.execute()
    if joined == len(json.loads(rec["chunks"])):
        _join(r, work, export_id)
    return "rendered"


def _fail(r, work: Path, export_id: str, error: str) -> None:
    if store.finish(r, export_id, FAILED, error):
        store.remove_files(work, export_id)


def _join(r, work: Path, export_id: str) -> None:
    rec = store.record(r, export_id)
    if rec is None or rec.get("state"):
        return
    request = store.request_of(r, rec, export_id)
    ranges = json.loads(rec["chunks"])
    paths = store.output_paths(work, export_id)
    segments = [store.segment_path(work, export_id, k) for k in range(len(ranges))]
    try:
        write_vtt(paths["vtt"], request)
        seconds = join_segments(segments, paths["mp4"], request.frames)
    except (RenderError, OSError) as exc:
        _fail(r, work, export_id, str(exc))
        return
    if store.finish(r, export_id, DONE, join_seconds=round(seconds, 4)):
        store.remove_files(work, export_id, outputs=False)
    else:  # cancelled while joining: the file goes
        state = (store.record(r, export_id) or {}).get("state")
        if state in (CANCELLED, FAILED):
            store.remove_files(work, export_id)
