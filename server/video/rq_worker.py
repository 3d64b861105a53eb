"""`mms-player worker`: an RQ worker for video chunks with its own headless Chromium.

An RQ SimpleWorker (jobs run in the worker process, so one browser serves every job it takes),
with a heartbeat thread while a chunk renders: the chunk's entry in RQ's StartedJobRegistry then
expires `abandon_after` seconds after its worker died (instead of after the whole job timeout), and
RQ's abandoned-job handling (run by every worker's maintenance, every `maintenance_interval`)
re-queues it when it has retries left.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path

from .browsers import BrowserSession, reap_orphans
from .rq_store import QUEUE
from .rq_tasks import WorkerContext, set_context

log = logging.getLogger(__name__)

ABANDON_AFTER = 30  # seconds without a heartbeat before a running chunk counts as abandoned
HEARTBEAT_EVERY = 5.0  # seconds between heartbeats while a chunk renders
MAINTENANCE_INTERVAL = 15  # seconds between RQ's registry clean-ups (abandoned jobs are re-queued there)


def worker_class():
    from rq import SimpleWorker
    from rq.worker import WorkerStatus

    class ChunkWorker(SimpleWorker):
        abandon_after = ABANDON_AFTER
        heartbeat_every = HEARTBEAT_EVERY

        def get_heartbeat_ttl(self, job, working_time: float = 0.0) -> int:
            return int(self.abandon_after)

        @property
        def beat_every(self) -> float:  # well inside the TTL, so a live worker's entry never expires
            return min(self.heartbeat_every, self.abandon_after / 3.0)

        def execute_job(self, job, queue) -> None:
            execution = self.prepare_execution(job)
            stop = threading.Event()
            beat = threading.Thread(target=self._beat, args=(job, execution, stop), daemon=True,
                                    name="mms-worker-heartbeat")
            beat.start()
            try:
                self.perform_job(job, queue, execution)
            finally:
                stop.set()
                beat.join(timeout=10)
            self.set_state(WorkerStatus.IDLE)

        def unsubscribe(self) -> None:
            # RQ's own waits for its pubsub thread, which polls every 60 s: a worker stopped after a
            # job then took a minute to exit. The thread is a daemon; give it a second.
            if self.pubsub_thread:
                self.pubsub.unsubscribe()
                self.pubsub_thread.stop(timeout=1)
                self.pubsub.close()

        def _beat(self, job, execution, stop: threading.Event) -> None:
            while not stop.wait(self.beat_every):
                try:
                    self.maintain_heartbeats(job, execution)
                except Exception as exc:  # noqa: BLE001 - a missed beat is retried; Redis may blink
                    log.warning("heartbeat for %s failed: %s", job.id, exc)

    return ChunkWorker


def run_worker(redis_url: str, work_dir: Path | None = None, burst: bool = False, name: str | None = None,
               abandon_after: int = ABANDON_AFTER, maintenance_interval: int = MAINTENANCE_INTERVAL) -> bool:
    """Work on the video queue until stopped (or, with `burst`, until it is empty)."""
    from redis import Redis

    from server import close_app, create_app

    reap_orphans()  # Chromium left by a worker of this machine that was killed
    connection = Redis.from_url(redis_url)
    config: dict[str, object] = {"redis_url": redis_url}
    if work_dir is not None:
        config["work_dir"] = str(work_dir)
    app = create_app(config)
    session = BrowserSession()
    set_context(WorkerContext(app, session, Path(work_dir) if work_dir else None))
    cls = worker_class()
    cls.abandon_after = abandon_after
    worker = cls([QUEUE], connection=connection, name=name, maintenance_interval=maintenance_interval,
                 worker_ttl=max(20, abandon_after))
    try:
        return worker.work(burst=burst, with_scheduler=False)
    finally:
        set_context(None)
        session.close()
        close_app(app)
