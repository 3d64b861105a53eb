"""The video job service the route and `mms-player render` share: MMS -> plan -> animation GLB -> job.

The MMS is planned and realised once, here, in the server's compute pool; the job carries the
animation GLB and the render page plays it. Which runner takes the job is the server's
configuration: RQ on Redis when `redis_url` is set, else the embedded runner.
"""

from __future__ import annotations

import threading
from dataclasses import replace

from converter.pipeline import PlanOptions, RealizeOptions
from converter.writers.glb import annotation_dicts

from ..errors import ApiError
from ..state import ServerState
from .jobs import InProcessRunner, JobRunner, clean_work_dir
from .spec import RenderRequest, frame_count

_start_lock = threading.Lock()


def runner_of(app, s: ServerState) -> JobRunner:
    """The app's job runner, started on first use (RqRunner with `redis_url`, else InProcessRunner)."""
    if s.video is None:
        with _start_lock:
            if s.video is None:
                c = s.config
                if c.redis_url:
                    from .rq_runner import RqRunner

                    s.video = RqRunner(c.redis_url, c.work_path, queue_size=c.video_queue,
                                       timeout=c.video_timeout, retries=c.video_retries,
                                       keep_jobs=c.video_keep_jobs)
                else:
                    s.video = InProcessRunner(app, c.work_path, c.video_workers, c.video_queue,
                                              c.video_timeout, c.video_retries, c.video_keep_jobs)
    return s.video


def prepare_work_dir(config) -> None:
    """At start: the embedded runner's folder is cleaned of what no live job owns; a queue's folder
    is shared with its workers and housekept by the RQ runner instead."""
    if not config.redis_url:
        clean_work_dir(config.work_path)
    else:
        config.work_path.mkdir(parents=True, exist_ok=True)


def check_frames(config, fps: int, duration: float) -> None:
    limit = config.video_max_frames
    frames = frame_count(duration, fps)
    if frames > limit:
        raise ApiError.one(413, f"the video would have {frames} frames, more than the {limit} "
                                "this server renders", code="too-many-frames", field="fps", value=str(frames),
                           hint="lower fps, or a shorter MMS")


def prepare_export(s: ServerState, data: bytes, plan: PlanOptions, request: RenderRequest,
                   mirror: bool = False) -> RenderRequest:
    """`request` with the animation the MMS `data` makes at the video's fps (ApiError for bad input)."""
    def work() -> RenderRequest:
        planned = s.engine.plan(data, plan)
        check_frames(s.config, request.fps, planned.plan.duration)
        result = s.engine.realize_plan(planned.plan, RealizeOptions(fps=float(request.fps), mirror=mirror))
        glb = s.engine.write(result, "glb")
        return replace(request, animation=glb, duration=float(result.motion.duration),
                       rows=tuple(annotation_dicts(result.motion)))

    return s.compute.run(work)


def start_export(app, s: ServerState, data: bytes, plan: PlanOptions, request: RenderRequest,
                 mirror: bool = False) -> str:
    """Plan, realise and queue an export -> the job id (QueueFullError when the queue is full)."""
    request = prepare_export(s, data, plan, request, mirror)
    if not s.config.render_page_path.is_file():
        raise ApiError.one(503, "video export needs the web build: the render page is missing",
                           code="not-built", hint="run `npm run build` (it writes web/dist/render.html)")
    return runner_of(app, s).submit(request)
