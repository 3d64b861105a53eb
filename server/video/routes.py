"""/api/video: start an MP4 export, follow it (status, server-sent events), fetch the MP4 and WebVTT."""

from __future__ import annotations

import json
import re
import time

from flask import Blueprint, Response, current_app, jsonify, request, send_file

from converter.cameras import CAMERAS, DEFAULT_CAMERA
from converter.limits import MAX_FPS

from ..api import plan_settings, read_mms
from ..errors import ApiError
from ..inputs import Options, options_of
from ..state import ServerState, state
from .jobs import FINISHED, QueueFullError
from .service import runner_of, start_export
from .spec import MAX_CHUNKS, ROUTES, RenderRequest, output_size

bp = Blueprint("video", __name__, url_prefix="/api/video")
JOB_ID = re.compile(r"^[0-9a-f]{32}$")
HEARTBEAT = 15.0  # seconds between SSE comments while nothing changes


def runner(s: ServerState | None = None):
    """The app's job runner (server/video/service.py), started on first use."""
    return runner_of(current_app._get_current_object(), s or state())


def _param(opts: Options, name: str) -> str:
    """Upstream spells the size options with dashes (res-x); underscores work too."""
    alt = name.replace("-", "_")
    return alt if alt in opts.values and name not in opts.values else name


def render_request(opts: Options) -> RenderRequest:
    """The export the options ask for (the animation is filled in once realised); errors collect on `opts`."""
    c = state().config
    res_x = opts.integer(_param(opts, "res-x"), 1080, 16, c.video_max_side)
    res_y = opts.integer(_param(opts, "res-y"), 1920, 16, c.video_max_side)
    pct = opts.number(_param(opts, "render-size-pct"), 100.0, 1.0, 100.0)
    fps = opts.integer("fps", 60, 1, int(min(MAX_FPS, c.max_fps)))
    subtitles = opts.flag("subtitles")
    camera = opts.choice("camera", DEFAULT_CAMERA, CAMERAS)
    route = opts.choice("route", c.video_route if c.video_route in ROUTES else "auto", (*ROUTES, "auto"))
    chunks = opts.integer("chunks", 0, 0, MAX_CHUNKS)  # 0: the server's choice
    width, height = output_size(res_x, res_y, pct)
    return RenderRequest(animation=b"", duration=0.0, width=width, height=height, fps=fps,
                         subtitles=subtitles, camera=camera, route=route, chunks=chunks)


@bp.post("")
def start():
    opts = options_of(request)
    settings = plan_settings(opts)
    req = render_request(opts)
    mirror = opts.flag("mirror")
    opts.raise_if_bad()  # bad options are answered before any planning, as on the other routes
    data = read_mms()
    s = state()
    try:
        job_id = start_export(current_app._get_current_object(), s, data, settings, req, mirror)
    except QueueFullError as exc:
        raise ApiError.one(429, f"too many video exports waiting ({exc}); try again later",
                           code="queue-full") from None
    body = runner(s).status(job_id)
    body["links"] = _links(job_id)
    resp = jsonify(body)
    resp.status_code = 202
    resp.headers["Location"] = f"/api/video/{job_id}"
    return resp


def _links(job_id: str) -> dict:
    base = f"/api/video/{job_id}"
    return {"self": base, "file": f"{base}/file", "vtt": f"{base}/vtt", "events": f"{base}/events"}


def _job(job_id: str) -> dict:
    status = runner().status(job_id) if JOB_ID.match(job_id) else None
    if status is None:
        raise ApiError.one(404, "no such video job", code="unknown-job", value=job_id[:64])
    return status


@bp.get("/<job_id>")
def status(job_id: str):
    body = _job(job_id)
    body["links"] = _links(job_id)
    return jsonify(body)


@bp.delete("/<job_id>")
def cancel(job_id: str):
    _job(job_id)
    cancelled = runner().cancel(job_id)
    return jsonify({**runner().status(job_id), "cancel_requested": cancelled})


def _finished_file(job_id: str, kind: str):
    body = _job(job_id)
    path = runner().file(job_id, kind)
    if path is None:
        if body["state"] in FINISHED:
            raise ApiError.one(404 if body["state"] != "done" else 410, f"the job {body['state']}: no file",
                               code="no-file", value=body.get("error"))
        raise ApiError.one(409, f"the video is not ready (state {body['state']})", code="not-ready",
                           hint="wait for state 'done' (GET /api/video/<id> or /events)")
    return path


@bp.get("/<job_id>/file")
def file(job_id: str):
    path = _finished_file(job_id, "mp4")
    return send_file(path, mimetype="video/mp4", as_attachment=True, download_name="mms.mp4")


@bp.get("/<job_id>/vtt")
def vtt(job_id: str):
    path = _finished_file(job_id, "vtt")
    return send_file(path, mimetype="text/vtt", as_attachment=False, download_name="mms.vtt")


@bp.get("/<job_id>/events")
def events(job_id: str):
    """Server-sent events: one `progress` event per change, then one `done`/`failed`/`cancelled`."""
    first = _job(job_id)
    run = runner()

    def stream():
        last = None
        current = first
        while True:
            if current is None:
                return
            if current != last:
                kind = current["state"] if current["state"] in FINISHED else "progress"
                yield f"event: {kind}\ndata: {json.dumps(current)}\n\n"
                if current["state"] in FINISHED:
                    return
                last = current
            else:
                yield ": keep-alive\n\n"
            if hasattr(run, "wait"):
                current = run.wait(job_id, timeout=HEARTBEAT, since=last)
            else:  # a runner without change notification (e.g. a distributed queue): poll
                time.sleep(0.5)
                current = run.status(job_id)

    return Response(stream(), mimetype="text/event-stream",
                    headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})
