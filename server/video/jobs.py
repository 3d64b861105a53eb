"""Video export jobs behind a small interface (submit / status / cancel), with an in-process default.

InProcessRunner: a bounded queue and N worker threads, each owning one reusable headless Chromium.
Files are written to a temp name and renamed into place when complete, so a file that exists is
whole; a crashed browser retries the job on a fresh one (up to `retries` times), then fails it.
docs/video.md shows how a distributed queue (RQ on Redis) implements the same interface.
"""

from __future__ import annotations

import logging
import os
import queue
import shutil
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from .browsers import BrowserSession
from .capture import BrowserCrashError, CancelledError, RenderError, render_mp4
from .spec import RenderRequest
from .vtt import webvtt

log = logging.getLogger(__name__)

QUEUED, RUNNING, DONE, FAILED, CANCELLED = "queued", "running", "done", "failed", "cancelled"
FINISHED = (DONE, FAILED, CANCELLED)
KILL_GRACE = 10.0  # seconds past the deadline before a hung browser is killed


class QueueFullError(Exception):
    """More jobs waiting than the runner accepts."""


class JobRunner(Protocol):
    def submit(self, request: RenderRequest) -> str: ...

    def status(self, job_id: str) -> dict | None: ...

    def cancel(self, job_id: str) -> bool: ...

    def file(self, job_id: str, kind: str = "mp4") -> Path | None: ...

    def close(self) -> None: ...


@dataclass
class Job:
    id: str
    request: RenderRequest
    state: str = QUEUED
    frames_done: int = 0
    frames_total: int = 0
    attempts: int = 0
    error: str | None = None
    created: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    duration: float | None = None
    cancel_requested: bool = False
    files: dict[str, Path] = field(default_factory=dict)
    route: str | None = None  # the route the export took ("auto" resolved)

    def to_dict(self) -> dict:
        progress = self.frames_done / self.frames_total if self.frames_total else 0.0
        return {
            "id": self.id, "state": self.state, "progress": round(1.0 if self.state == DONE else progress, 4),
            "frames_done": self.frames_done, "frames_total": self.frames_total, "attempts": self.attempts,
            "error": self.error, "created": self.created, "started": self.started, "finished": self.finished,
            "duration": self.duration, "width": self.request.width, "height": self.request.height,
            "fps": self.request.fps, "route": self.route or self.request.route,
            "subtitles": self.request.subtitles,
        }


def job_paths(work_dir: Path, job_id: str) -> dict[str, Path]:
    return {"mp4": work_dir / f"{job_id}.mp4", "vtt": work_dir / f"{job_id}.vtt"}


def clean_work_dir(work_dir: Path) -> None:
    """At start: no job survives a restart, so every file a previous run left (done or partial) goes."""
    work_dir.mkdir(parents=True, exist_ok=True)
    for path in work_dir.iterdir():
        if path.is_file() and (path.suffix in (".mp4", ".vtt", ".part")):
            path.unlink(missing_ok=True)


def prune_dead_instances(root: Path) -> None:
    """Remove the default work folders (`pid-<n>`) of server processes that are gone."""
    if not root.is_dir():
        return
    for folder in root.glob("pid-*"):
        pid = folder.name[4:]
        if folder.is_dir() and pid.isdigit() and not Path(f"/proc/{pid}").exists():
            shutil.rmtree(folder, ignore_errors=True)


def write_atomically(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.part")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def run_render_job(browser_session: BrowserSession, app, job: Job, work_dir: Path, deadline: float,
                   on_progress=None) -> None:
    """One attempt of `job`: render to a temp file, write the VTT, rename both into place."""
    final = job_paths(work_dir, job.id)
    tmp = work_dir / f".{job.id}.{job.attempts}.mp4.part"

    def progress(done: int, total: int) -> bool:
        job.frames_done, job.frames_total = done, total
        if on_progress:
            on_progress(job)
        return not job.cancel_requested and time.time() < deadline

    watchdog = threading.Timer(max(0.0, deadline - time.time()) + KILL_GRACE, browser_session.kill)
    watchdog.daemon = True
    watchdog.start()
    try:
        outcome = render_mp4(browser_session.browser(), app, job.request, tmp, progress)
        if not tmp.is_file() or tmp.stat().st_size == 0:
            raise RenderError("the encoder produced no file")
        write_atomically(final["vtt"], webvtt(outcome.rows).encode("utf-8"))
        os.replace(tmp, final["mp4"])
        job.duration, job.route = outcome.duration, outcome.route
        job.files = final
    finally:
        watchdog.cancel()
        tmp.unlink(missing_ok=True)


class InProcessRunner:
    def __init__(self, app, work_dir: str | Path, workers: int = 1, queue_size: int = 8,
                 timeout: float = 900.0, retries: int = 1, keep_jobs: int = 50) -> None:
        self.app = app
        self.work_dir = Path(work_dir)
        clean_work_dir(self.work_dir)
        self.timeout, self.retries, self.keep_jobs = timeout, retries, keep_jobs
        self.queue_size = queue_size
        self._jobs: dict[str, Job] = {}
        self._lock = threading.Lock()
        self._changed = threading.Condition(self._lock)
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self.sessions: list[BrowserSession] = []
        self._threads = [threading.Thread(target=self._work, name=f"mms-video-{i}", daemon=True)
                         for i in range(max(1, workers))]
        for t in self._threads:
            t.start()

    # -- the interface ----------------------------------------------------------------------------
    def submit(self, request: RenderRequest) -> str:
        with self._lock:
            waiting = sum(1 for j in self._jobs.values() if j.state == QUEUED)
            if waiting >= self.queue_size:
                raise QueueFullError(f"{waiting} video jobs are waiting already")
            job = Job(id=uuid.uuid4().hex, request=request)
            self._jobs[job.id] = job
        self._queue.put(job)
        return job.id

    def status(self, job_id: str) -> dict | None:
        with self._lock:
            job = self._jobs.get(job_id)
            return job.to_dict() if job else None

    def cancel(self, job_id: str) -> bool:
        with self._lock:
            job = self._jobs.get(job_id)
            if job is None or job.state in FINISHED:
                return False
            job.cancel_requested = True
            if job.state == QUEUED:
                self._finish(job, CANCELLED, "cancelled")
            return True

    def file(self, job_id: str, kind: str = "mp4") -> Path | None:
        with self._lock:
            job = self._jobs.get(job_id)
            path = job.files.get(kind) if job and job.state == DONE else None
        return path if path is not None and path.is_file() else None

    def wait(self, job_id: str, timeout: float | None = None, since: dict | None = None) -> dict | None:
        """Block until the job changes from `since` (or finishes); the current status."""
        end = None if timeout is None else time.time() + timeout
        with self._changed:
            while True:
                job = self._jobs.get(job_id)
                if job is None:
                    return None
                now = job.to_dict()
                if now != since or job.state in FINISHED:
                    return now
                left = None if end is None else end - time.time()
                if left is not None and left <= 0:
                    return now
                self._changed.wait(left)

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

    # -- workers ----------------------------------------------------------------------------------
    def _finish(self, job: Job, state: str, error: str | None = None) -> None:
        job.state, job.error, job.finished = state, error, time.time()
        self._changed.notify_all()

    def _notify(self, _job: Job) -> None:
        with self._changed:
            self._changed.notify_all()

    def _work(self) -> None:
        session = BrowserSession()
        with self._lock:
            self.sessions.append(session)
        try:
            while True:
                job = self._queue.get()
                if job is None:
                    return
                self._run(job, session)
                self._prune()
        finally:
            session.close()

    def _run(self, job: Job, session: BrowserSession) -> None:
        with self._lock:
            if job.state != QUEUED:
                return
            job.state, job.started = RUNNING, time.time()
            self._changed.notify_all()
        deadline = job.started + self.timeout
        state, error = FAILED, None
        while True:
            job.attempts += 1
            try:
                run_render_job(session, self.app, job, self.work_dir, deadline, self._notify)
                state = DONE
            except BrowserCrashError as exc:
                session.discard()
                if time.time() >= deadline:  # the watchdog killed a hung page
                    error = f"the export took longer than {self.timeout:g} s (the page stopped responding)"
                elif job.attempts <= self.retries and not job.cancel_requested:
                    log.warning("video job %s: %s; retrying on a fresh browser", job.id, exc)
                    continue
                else:
                    error = str(exc)
            except CancelledError:
                if job.cancel_requested:
                    state, error = CANCELLED, "cancelled"
                else:
                    error = f"the export took longer than {self.timeout:g} s"
            except RenderError as exc:
                error = str(exc)
            except Exception:  # noqa: BLE001 - a job never takes its worker down
                log.exception("video job %s failed", job.id)
                session.discard()
                error = "internal error during the export"
            break
        with self._lock:
            self._finish(job, state, error)

    def _prune(self) -> None:
        """Keep the newest `keep_jobs` finished jobs; delete older ones with their files."""
        with self._lock:
            done = sorted((j for j in self._jobs.values() if j.state in FINISHED), key=lambda j: j.finished)
            for job in done[: max(0, len(done) - self.keep_jobs)]:
                for path in job_paths(self.work_dir, job.id).values():
                    path.unlink(missing_ok=True)
                del self._jobs[job.id]
