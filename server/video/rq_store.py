"""An export's record in Redis, read and written by the web processes and the RQ workers alike.

Keys (prefix mms-player:video:): `<id>` a hash (the request, the chunk ranges, created/started/finished,
the final state and error, the stop flag, the route); `<id>:glb` the animation; `<id>:done`,
`<id>:attempts`, `<id>:seconds` hashes by chunk index; `<id>:joined` the set of chunks whose
segment is in place; `active` and `finished` sorted sets of export ids. Everything a status needs
is here, so any web process (a restarted one too) answers for any export.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from .jobs import CANCELLED, DONE, FAILED, FINISHED, QUEUED, RUNNING, Chunk, Job
from .spec import RenderRequest

PREFIX = "mms-player:video:"
QUEUE = "mms-player-video"
ACTIVE, ENDED = PREFIX + "active", PREFIX + "finished"
KEEP_SECONDS = 7 * 24 * 3600  # a finished export's record expires after this (files: video_keep_jobs)


def key(export_id: str, part: str = "") -> str:
    return f"{PREFIX}{export_id}{':' + part if part else ''}"


def chunk_job_id(export_id: str, index: int) -> str:
    return f"{export_id}-{index:04d}"


def segment_path(work_dir: Path, export_id: str, index: int) -> Path:
    return work_dir / f".{export_id}.chunks" / f"{index:04d}.mp4"


def output_paths(work_dir: Path, export_id: str) -> dict[str, Path]:
    return {"mp4": work_dir / f"{export_id}.mp4", "vtt": work_dir / f"{export_id}.vtt"}


def text(value) -> str:
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def create(r, export_id: str, request: RenderRequest, ranges: list[tuple[int, int]], work_dir: Path,
           timeout: float) -> None:
    now = time.time()
    with r.pipeline() as p:
        p.hset(key(export_id), mapping={"request": json.dumps(request.to_dict()),
                                        "chunks": json.dumps(ranges), "work_dir": str(work_dir),
                                        "created": now, "timeout": timeout})
        p.set(key(export_id, "glb"), request.animation)
        p.zadd(ACTIVE, {export_id: now})
        p.execute()


def record(r, export_id: str) -> dict[str, str] | None:
    raw = r.hgetall(key(export_id))
    return {text(k): text(v) for k, v in raw.items()} if raw else None


def request_of(r, rec: dict[str, str], export_id: str) -> RenderRequest:
    return RenderRequest.from_dict(json.loads(rec["request"]), r.get(key(export_id, "glb")) or b"")


def stopped(r, export_id: str) -> bool:
    """Cancelled or finished: a running chunk stops at its next progress report."""
    stop, state = r.hmget(key(export_id), "stop", "state")
    return bool(stop) or bool(state)


def finish(r, export_id: str, state: str, error: str | None = None, **fields) -> bool:
    """Set the final state once (the first caller wins) -> whether this call set it."""
    if not r.hsetnx(key(export_id), "state", state):
        return False
    now = time.time()
    mapping = {"finished": now, "stop": 1 if state != DONE else 0, **fields}
    if error:
        mapping["error"] = error
    with r.pipeline() as p:
        p.hset(key(export_id), mapping=mapping)
        p.zrem(ACTIVE, export_id)
        p.zadd(ENDED, {export_id: now})
        for part in ("", "glb", "done", "attempts", "seconds", "joined"):
            p.expire(key(export_id, part), KEEP_SECONDS)
        p.delete(key(export_id, "glb"))
        p.execute()
    return True


def remove_files(work_dir: Path, export_id: str, outputs: bool = True) -> None:
    shutil.rmtree(work_dir / f".{export_id}.chunks", ignore_errors=True)
    if outputs:
        for path in output_paths(work_dir, export_id).values():
            path.unlink(missing_ok=True)


def forget(r, work_dir: Path, export_id: str) -> None:
    """An export's keys and files, gone (pruning)."""
    remove_files(work_dir, export_id)
    with r.pipeline() as p:
        p.delete(*(key(export_id, part) for part in ("", "glb", "done", "attempts", "seconds", "joined")))
        p.zrem(ACTIVE, export_id)
        p.zrem(ENDED, export_id)
        p.execute()


_RQ_STATES = {"queued": QUEUED, "deferred": QUEUED, "scheduled": QUEUED, "started": RUNNING,
              "finished": DONE, "failed": FAILED, "stopped": CANCELLED, "canceled": CANCELLED}


def job_of(r, export_id: str, rq_states: dict[int, str] | None = None) -> Job | None:
    """The export as a Job (its to_dict() is the status JSON); `rq_states` are the chunks' RQ states."""
    rec = record(r, export_id)
    if rec is None or "request" not in rec:
        return None
    request = RenderRequest.from_dict(json.loads(rec["request"]), b"")
    ranges = json.loads(rec["chunks"])
    with r.pipeline() as p:
        for part in ("done", "attempts", "seconds"):
            p.hgetall(key(export_id, part))
        p.smembers(key(export_id, "joined"))
        done, attempts, seconds, joined = p.execute()
    done = {int(k): int(v) for k, v in done.items()}
    attempts = {int(k): int(v) for k, v in attempts.items()}
    seconds = {int(k): json.loads(v) for k, v in seconds.items()}
    joined = {int(text(k)) for k in joined}
    final = rec.get("state")
    chunks = []
    for k, (a, b) in enumerate(ranges):
        if k in joined:
            state = DONE
        else:
            state = _RQ_STATES.get((rq_states or {}).get(k, "queued"), QUEUED)
            if state == DONE:  # the task returned without a segment: it stopped
                state = CANCELLED
        if final in (FAILED, CANCELLED) and state in (QUEUED, RUNNING):
            state = CANCELLED
        chunks.append(Chunk(k, a, b, state, done.get(k, b - a if k in joined else 0), attempts.get(k, 0),
                            seconds.get(k, {})))
    job = Job(id=export_id, request=request, chunks=chunks, error=rec.get("error"),
              created=float(rec["created"]), started=float(rec["started"]) if "started" in rec else None,
              finished=float(rec["finished"]) if "finished" in rec else None,
              join_seconds=float(rec["join_seconds"]) if "join_seconds" in rec else None,
              route=rec.get("route"))
    if final in FINISHED:
        job.state = final
    elif any(c.state in (RUNNING, DONE) for c in chunks) or job.started:
        job.state = RUNNING
    return job
