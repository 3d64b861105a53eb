"""The JobRunner over RQ on Redis: each chunk of an export is an RQ job that any `mms-player worker`
(server/video/rq_worker.py) takes; the export's record lives in Redis (server/video/rq_store.py), so
every web process, a restarted one too, answers for it. The web side needs no browser.

Needs the optional extra: `pip install -e '.[queue]'` (rq, redis) and a Redis server.
"""

from __future__ import annotations

import json
import time
import uuid
from pathlib import Path

from . import rq_store as store
from .jobs import FAILED, FINISHED, QUEUED, QueueFullError
from .spec import RenderRequest, chunk_ranges, default_chunks

JOB_MARGIN = 120  # seconds RQ's own job timeout allows beyond the export's


class RqRunner:
    def __init__(self, redis_url: str, work_dir: str | Path, queue_size: int = 8, timeout: float = 900.0,
                 retries: int = 1, keep_jobs: int = 50) -> None:
        try:
            from redis import Redis
            from rq import Queue
        except ImportError as exc:  # the optional extra is missing
            raise RuntimeError("video jobs on Redis need rq and redis: "
                               "pip install 'mms-player[queue]'") from exc
        self.redis = Redis.from_url(redis_url)
        self.queue = Queue(store.QUEUE, connection=self.redis)
        self.work_dir = Path(work_dir)
        self.work_dir.mkdir(parents=True, exist_ok=True)
        self.queue_size, self.timeout, self.retries, self.keep_jobs = queue_size, timeout, retries, keep_jobs

    def workers(self) -> int:
        """Live workers listening on the video queue."""
        from rq import Worker

        return Worker.count(queue=self.queue)

    # -- the interface ----------------------------------------------------------------------------
    def submit(self, request: RenderRequest) -> str:
        from rq import Retry

        self._prune()
        waiting = sum(1 for i in self.redis.zrange(store.ACTIVE, 0, -1)
                      if not self.redis.hexists(store.key(store.text(i)), "started"))
        if waiting >= self.queue_size:
            raise QueueFullError(f"{waiting} video jobs are waiting already")
        export_id = uuid.uuid4().hex
        n = request.chunks or default_chunks(request.frames, request.fps, max(1, self.workers()))
        ranges = chunk_ranges(request.frames, n)
        store.create(self.redis, export_id, request, ranges, self.work_dir, self.timeout)
        for k in range(len(ranges)):
            self.queue.enqueue("server.video.rq_tasks.render_chunk", export_id, k,
                               job_id=store.chunk_job_id(export_id, k),
                               job_timeout=int(self.timeout) + JOB_MARGIN,
                               retry=Retry(max=self.retries) if self.retries > 0 else None,
                               result_ttl=store.KEEP_SECONDS, failure_ttl=store.KEEP_SECONDS,
                               description=f"video {export_id} chunk {k + 1}/{len(ranges)}")
        return export_id

    def status(self, export_id: str) -> dict | None:
        job = store.job_of(self.redis, export_id, self._rq_states(export_id))
        if job is None:
            return None
        if job.state not in FINISHED:
            failed = [c for c in job.chunks if c.state == FAILED]
            if failed:  # RQ gave up on a chunk (retries spent, or its worker died with none left)
                error = self._chunk_error(export_id, failed[0].index)
                if store.finish(self.redis, export_id, FAILED, error):
                    store.remove_files(self.work_dir, export_id)
                job = store.job_of(self.redis, export_id, self._rq_states(export_id))
        return job.to_dict()

    def cancel(self, export_id: str) -> bool:
        from rq.job import Job as RqJob

        rec = store.record(self.redis, export_id)
        if rec is None or rec.get("state"):
            return False
        self.redis.hset(store.key(export_id), "stop", 1)  # running chunks stop at their next report
        for k in range(len(json.loads(rec["chunks"]))):
            try:
                job = RqJob.fetch(store.chunk_job_id(export_id, k), connection=self.redis)
                if job.get_status() in ("queued", "deferred", "scheduled"):
                    job.cancel()
            except Exception:  # noqa: BLE001 - gone already, or started meanwhile (it stops itself)
                pass
        if store.finish(self.redis, export_id, "cancelled", "cancelled"):
            store.remove_files(self.work_dir, export_id)
        return True

    def file(self, export_id: str, kind: str = "mp4") -> Path | None:
        status = self.status(export_id)
        if status is None or status["state"] != "done":
            return None
        path = store.output_paths(self.work_dir, export_id).get(kind)
        return path if path is not None and path.is_file() else None

    def wait(self, export_id: str, timeout: float | None = None, since: dict | None = None) -> dict | None:
        """Poll until the export changes from `since` (or finishes)."""
        end = None if timeout is None else time.time() + timeout
        while True:
            now = self.status(export_id)
            if now is None or now != since or now["state"] in FINISHED:
                return now
            if end is not None and time.time() >= end:
                return now
            time.sleep(0.25)

    def close(self) -> None:
        self.redis.close()

    # -- helpers ----------------------------------------------------------------------------------
    def _rq_states(self, export_id: str) -> dict[int, str]:
        from rq.job import Job as RqJob

        rec = store.record(self.redis, export_id)
        if rec is None or "chunks" not in rec:
            return {}
        n = len(json.loads(rec["chunks"]))
        jobs = RqJob.fetch_many([store.chunk_job_id(export_id, k) for k in range(n)], connection=self.redis)
        return {k: (str(j.get_status(refresh=False).value) if j is not None and j.get_status(refresh=False)
                    else QUEUED) for k, j in enumerate(jobs)}

    def _chunk_error(self, export_id: str, index: int) -> str:
        from rq.job import Job as RqJob

        try:
            job = RqJob.fetch(store.chunk_job_id(export_id, index), connection=self.redis)
            result = job.latest_result()
            text = (result.exc_string or "").strip().splitlines() if result else []
        except Exception:  # noqa: BLE001
            text = []
        last = text[-1][:300] if text else "its worker stopped and no retry was left"
        return f"chunk {index + 1} failed: {last}"

    def _prune(self) -> None:
        """Keep the newest `keep_jobs` finished exports; older ones go with their files."""
        old = self.redis.zrange(store.ENDED, 0, -(self.keep_jobs + 1))
        for export_id in old:
            store.forget(self.redis, self.work_dir, store.text(export_id))
