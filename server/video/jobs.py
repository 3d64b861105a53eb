"""Video export jobs behind a small interface (submit / status / cancel / file), with an embedded default.

An export is split into chunks (frame ranges, server/video/segments.py); each chunk is rendered by
one browser into a segment, and the segments are joined without re-encoding. A chunk whose browser
crashed is retried alone on a fresh browser (up to `retries` times); progress is the sum over chunks.

InProcessRunner (the default): a bounded queue of chunks and N worker threads, each owning one
reusable headless Chromium, so one export uses up to N browsers at once. Its job statuses are also
files in the work folder (server/video/jobfiles.py), so every web process sharing that folder answers
for every job. server/video/rq_runner.py runs the same chunks on RQ workers over Redis.
"""

from __future__ import annotations

import logging
import queue
import shutil
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from .browsers import BrowserSession
from .capture import BrowserCrashError, CancelledError, RenderError
from .jobfiles import JobFiles, write_atomically
from .segments import join_segments, render_segment
from .spec import RenderRequest, chunk_ranges, default_chunks
from .vtt import webvtt

log = logging.getLogger(__name__)

QUEUED, RUNNING, DONE, FAILED, CANCELLED = "queued", "running", "done", "failed", "cancelled"
FINISHED = (DONE, FAILED, CANCELLED)
PUBLISH_EVERY = 0.25  # seconds between progress writes of a job's status file


class QueueFullError(Exception):
    """More jobs waiting than the runner accepts."""


class JobRunner(Protocol):
    def submit(self, request: RenderRequest) -> str: ...

    def status(self, job_id: str) -> dict | None: ...

    def cancel(self, job_id: str) -> bool: ...

    def file(self, job_id: str, kind: str = "mp4") -> Path | None: ...

    def close(self) -> None: ...


@dataclass
class Chunk:
    index: int
    start: int  # first frame
    end: int  # one past the last frame
    state: str = QUEUED
    frames_done: int = 0
    attempts: int = 0
    seconds: dict = field(default_factory=dict)  # load / render / encode / mux of the attempt that made it

    def to_dict(self) -> dict:
        return {"index": self.index, "start": self.start, "end": self.end, "state": self.state,
                "frames_done": self.frames_done, "attempts": self.attempts}


@dataclass
class Job:
    id: str
    request: RenderRequest
    chunks: list[Chunk] = field(default_factory=list)
    state: str = QUEUED
    error: str | None = None
    created: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    cancel_requested: bool = False
    join_seconds: float | None = None
    route: str | None = None  # the route the export took ("auto" resolved)

    @property
    def frames_total(self) -> int:
        return self.request.frames

    @property
    def frames_done(self) -> int:
        return sum(c.frames_done for c in self.chunks)

    @property
    def attempts(self) -> int:
        """The most attempts any chunk took (1 + its retries); 0 before any started."""
        return max((c.attempts for c in self.chunks), default=0)

    def timings(self) -> dict:
        """Seconds per stage, summed over the chunks (browser seconds, not wall time), and the join."""
        out: dict[str, float] = {}
        for c in self.chunks:
            for k, v in c.seconds.items():
                out[k] = out.get(k, 0.0) + v
        if self.join_seconds is not None:
            out["join"] = self.join_seconds
        return {k: round(v, 3) for k, v in out.items()}

    def to_dict(self) -> dict:
        """The job JSON of GET /api/video/<id> (both runners)."""
        total = self.frames_total
        progress = min(1.0, self.frames_done / total) if total else 0.0
        return {
            "id": self.id, "state": self.state, "progress": round(1.0 if self.state == DONE else progress, 4),
            "frames_done": self.frames_done, "frames_total": total, "attempts": self.attempts,
            "error": self.error, "created": self.created, "started": self.started, "finished": self.finished,
            "duration": self.request.duration, "width": self.request.width, "height": self.request.height,
            "fps": self.request.fps, "route": self.route or self.request.route,
            "subtitles": self.request.subtitles, "chunks": [c.to_dict() for c in self.chunks],
            "timings": self.timings(),
        }


def plan_chunks(request: RenderRequest, workers: int) -> list[Chunk]:
    """The request's chunks: as many as it asks for, else the runner's choice for `workers` browsers."""
    n = request.chunks or default_chunks(request.frames, request.fps, workers)
    return [Chunk(k, a, b) for k, (a, b) in enumerate(chunk_ranges(request.frames, n))]


def write_vtt(path: Path, request: RenderRequest) -> None:
    write_atomically(path, webvtt(request.rows).encode("utf-8"))


def prune_dead_instances(root: Path) -> None:
    """Remove the default work folders (`pid-<n>`) of server processes that are gone."""
    if not root.is_dir():
        return
    for folder in root.glob("pid-*"):
        pid = folder.name[4:]
        if folder.is_dir() and pid.isdigit() and not Path(f"/proc/{pid}").exists():
            shutil.rmtree(folder, ignore_errors=True)


def clean_work_dir(work_dir: Path) -> None:
    """At start: partial files and jobs of processes that are gone are deleted (JobFiles.clean)."""
    JobFiles(work_dir).clean()


class InProcessRunner:
    def __init__(self, app, work_dir: str | Path, workers: int = 1, queue_size: int = 8,
                 timeout: float = 900.0, retries: int = 1, keep_jobs: int = 50) -> None:
        self.app = app
        self.work_dir = Path(work_dir)
        self.files = JobFiles(self.work_dir)
        self.files.clean()
        self.workers = max(1, workers)
        self.timeout, self.retries, self.keep_jobs = timeout, retries, keep_jobs
        self.queue_size = queue_size
        self._jobs: dict[str, Job] = {}
        self._published: dict[str, float] = {}
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self._queue: queue.Queue[tuple[Job, Chunk] | None] = queue.Queue()
        self.sessions: list[BrowserSession] = []
        self._threads = [threading.Thread(target=self._work, name=f"mms-video-{i}", daemon=True)
                         for i in range(self.workers)]
        for t in self._threads:
            t.start()

    # -- the interface ----------------------------------------------------------------------------
    def submit(self, request: RenderRequest) -> str:
        with self._lock:
            waiting = sum(1 for j in self._jobs.values() if j.state == QUEUED)
            if waiting >= self.queue_size:
                raise QueueFullError(f"{waiting} video jobs are waiting already")
            job = Job(id=uuid.uuid4().hex, request=request, chunks=plan_chunks(request, self.workers))
            self._jobs[job.id] = job
            self._publish(job, force=True)
        for chunk in job.chunks:
            self._queue.put((job, chunk))
        return job.id

    def status(self, job_id: str) -> dict | None:
        with self._lock:
            job = self._jobs.get(job_id)
            if job is not None:
                return job.to_dict()
        return self.files.read(job_id)

    def cancel(self, job_id: str) -> bool:
        with self._lock:
            job = self._jobs.get(job_id)
            if job is not None:
                if job.state in FINISHED:
                    return False
                job.cancel_requested = True
                if job.state == QUEUED:
                    self._finish(job, CANCELLED, "cancelled")
                return True
        other = self.files.read(job_id)  # a job of another web process: it polls this file
        if other is None or other.get("state") in FINISHED:
            return False
        self.files.request_cancel(job_id)
        return True

    def file(self, job_id: str, kind: str = "mp4") -> Path | None:
        status = self.status(job_id)
        if status is None or status.get("state") != DONE:
            return None
        path = self.files.paths(job_id).get(kind)
        return path if path is not None and path.is_file() else None

    def wait(self, job_id: str, timeout: float | None = None, since: dict | None = None) -> dict | None:
        """Block until the job changes from `since` (or finishes); the current status."""
        end = None if timeout is None else time.time() + timeout
        with self._changed:
            while True:
                job = self._jobs.get(job_id)
                now = job.to_dict() if job else None
                if now is None:
                    break
                if now != since or job.state in FINISHED:
                    return now
                left = None if end is None else end - time.time()
                if left is not None and left <= 0:
                    return now
                self._changed.wait(left)
        while True:  # another process's job: poll its status file
            now = self.files.read(job_id)
            if now is None or now != since or now.get("state") in FINISHED:
                return now
            if end is not None and time.time() >= end:
                return now
            time.sleep(0.25)

    def close(self) -> None:
        for _ in self._threads:
            self._queue.put(None)
        with self._lock:
            for job in self._jobs.values():
                job.cancel_requested = True
                if job.state == QUEUED:
                    self._finish(job, CANCELLED, "the server stopped")
        for t in self._threads:
            t.join(timeout=60)

    # -- state ------------------------------------------------------------------------------------
    def _publish(self, job: Job, force: bool = False) -> None:
        """Write the job's status file (under the lock); progress at most every PUBLISH_EVERY s."""
        now = time.time()
        if force or now - self._published.get(job.id, 0.0) >= PUBLISH_EVERY:
            self._published[job.id] = now
            try:
                self.files.publish(job.to_dict())
            except OSError as exc:  # a full disk must not take the job down; other processes lag
                log.warning("video job %s: status file not written (%s)", job.id, exc)

    def _finish(self, job: Job, state: str, error: str | None = None) -> None:
        job.state, job.error, job.finished = state, error, time.time()
        for chunk in job.chunks:
            if chunk.state == QUEUED:
                chunk.state = CANCELLED
        if state != DONE:
            self.files.remove(job.id, keep_status=True)
        self._publish(job, force=True)
        self._changed.notify_all()

    def _stopped(self, job: Job) -> bool:
        if not job.cancel_requested and self.files.cancel_requested(job.id):
            job.cancel_requested = True
        return job.cancel_requested or job.state in FINISHED

    # -- workers ----------------------------------------------------------------------------------
    def _work(self) -> None:
        session = BrowserSession()
        with self._lock:
            self.sessions.append(session)
        try:
            while True:
                task = self._queue.get()
                if task is None:
                    return
                self._run(*task, session)
                self._prune()
        finally:
            session.close()

    def _run(self, job: Job, chunk: Chunk, session: BrowserSession) -> None:
        with self._lock:
            if self._stopped(job):
                if job.state not in FINISHED:
                    self._finish(job, CANCELLED, "cancelled")
                return
            if job.state == QUEUED:
                job.state, job.started = RUNNING, time.time()
            chunk.state = RUNNING
            self._publish(job, force=True)
            self._changed.notify_all()
        deadline = job.started + self.timeout
        outcome = self._render(job, chunk, session, deadline)
        with self._lock:
            if isinstance(outcome, tuple):
                state, error = outcome
                chunk.state = FAILED if state == FAILED else CANCELLED
                if job.state not in FINISHED:
                    self._finish(job, state, error)
                return
            chunk.state, chunk.seconds = DONE, outcome.seconds
            if job.state in FINISHED:  # the export failed or was cancelled meanwhile
                self.files.remove_chunks(job.id)
                return
            job.route = outcome.route
            last = all(c.state == DONE for c in job.chunks)
            self._publish(job, force=True)
            self._changed.notify_all()
        if last:
            self._join(job)

    def _render(self, job: Job, chunk: Chunk, session: BrowserSession, deadline: float):
        """Attempts at one chunk -> the RenderOutcome, or (state, error) when it ends otherwise."""
        out = self.files.chunk_dir(job.id) / f"{chunk.index:04d}.mp4"
        out.parent.mkdir(parents=True, exist_ok=True)

        def progress(done: int, _total: int) -> bool:
            with self._changed:
                chunk.frames_done = done
                self._publish(job)
                self._changed.notify_all()
                return not self._stopped(job) and time.time() < deadline

        while True:
            chunk.attempts += 1
            chunk.frames_done = 0  # a retry starts the chunk over
            try:
                return render_segment(session, self.app, job.request, chunk.start, chunk.end, out,
                                      deadline, progress)
            except BrowserCrashError as exc:
                session.discard()
                if time.time() >= deadline:  # the watchdog killed a hung page
                    return FAILED, (f"the export took longer than {self.timeout:g} s "
                                    "(the page stopped responding)")
                if chunk.attempts <= self.retries and not self._stopped(job):
                    log.warning("video job %s chunk %d: %s; retrying on a fresh browser",
                                job.id, chunk.index, exc)
                    continue
                return FAILED, str(exc)
            except CancelledError:
                if self._stopped(job):
                    return CANCELLED, "cancelled"
                return FAILED, f"the export took longer than {self.timeout:g} s"
            except RenderError as exc:
                return FAILED, str(exc)
            except Exception:  # noqa: BLE001 - a job never takes its worker down
                if self._stopped(job):  # its files were removed under it
                    return CANCELLED, "cancelled"
                log.exception("video job %s failed", job.id)
                session.discard()
                return FAILED, "internal error during the export"

    def _join(self, job: Job) -> None:
        """All chunks are done: join them, write the VTT, and only then say done."""
        paths = self.files.paths(job.id)
        segments = [self.files.chunk_dir(job.id) / f"{c.index:04d}.mp4" for c in job.chunks]
        try:
            write_vtt(paths["vtt"], job.request)
            seconds = join_segments(segments, paths["mp4"], job.frames_total)
        except (RenderError, OSError) as exc:
            with self._lock:
                self._finish(job, FAILED, str(exc))
            return
        with self._lock:
            job.join_seconds = seconds
            if self._stopped(job):  # cancelled while joining: the file goes
                self._finish(job, CANCELLED, "cancelled")
                return
            self.files.remove_chunks(job.id)
            self._finish(job, DONE)

    def _prune(self) -> None:
        """Keep the newest `keep_jobs` finished jobs (of every process), delete older ones and their files."""
        with self._lock:
            self.files.prune(self.keep_jobs)
            for job_id in [i for i, j in self._jobs.items() if j.state in FINISHED
                           and not (self.work_dir / f"{i}.json").exists()]:
                del self._jobs[job_id]
                self._published.pop(job_id, None)
