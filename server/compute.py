"""A bounded pool of worker processes for engine work: a few at once, a short queue, a deadline that holds.

Each worker is a forked copy of the server process, so it starts with the dictionary and the avatar
already loaded. A task is a module-level function `fn(context, *args)` (server/tasks.py); its result
travels back pickled. At the deadline the worker is killed (SIGKILL) and a fresh one is forked on the
next demand: an overrunning realisation stops for real instead of running on after its 503. A worker
whose memory grew past `max_rss_growth` after a task is retired too, so one big request does not leave
the server holding its peak for good.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import queue
import signal
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any, TypeVar

from converter.limits import LimitExceeded

from .errors import ApiError, limit_error
from .memory import trim

log = logging.getLogger(__name__)
T = TypeVar("T")
_PAGE = os.sysconf("SC_PAGE_SIZE")


def _rss(pid: int) -> int:
    """Resident bytes of a process (0 when it is gone)."""
    try:
        with open(f"/proc/{pid}/statm") as f:
            return int(f.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return 0


def _close_inherited(keep: int) -> None:
    """Close the sockets and pipes the fork copied from the server (its listening socket, client
    connections, the browser driver's pipes, other workers' pipes): a copy held here would keep a
    connection the server closed open, or a pipe from ever ending. Files (the dictionary's) stay."""
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        if fd <= 2 or fd == keep:
            continue
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith(("socket:", "pipe:")):
            try:
                os.close(fd)
            except OSError:
                pass


def _serve(conn: Connection, context: object, parent: int) -> None:
    """A worker's loop: run (fn, args) tasks until told to stop or the server process is gone."""
    _close_inherited(conn.fileno())
    # The server's signal handlers (gunicorn's) are not ours; Ctrl-C reaches the whole process group,
    # and the server stops its workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGQUIT, signal.SIGHUP, signal.SIGUSR1, signal.SIGUSR2):
        signal.signal(sig, signal.SIG_DFL)
    while True:
        if os.getppid() != parent:
            return
        try:
            if not conn.poll(1.0):
                continue
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        fn, args = task
        try:
            reply: tuple[str, Any] = ("ok", fn(context, *args))
        except ApiError as exc:
            reply = ("api", (exc.status, exc.errors, exc.warnings))
        except LimitExceeded as exc:
            reply = ("api", _api_args(limit_error(exc)))
        except MemoryError:
            reply = ("api", _api_args(ApiError.one(
                413, "the request needs more memory than this server gives one computation",
                code="too-much-memory", hint="send a shorter MMS, or a lower fps")))
        except Exception as exc:  # noqa: BLE001 - reported to the caller, which logs it
            reply = ("crash", f"{type(exc).__name__}: {exc}")
        try:
            conn.send(reply)
        except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
            conn.send(("crash", f"the result could not be sent back: {exc}"))
        del reply, task, fn, args
        trim()  # the worker's memory returns to about its start after a big task


def _api_args(exc: ApiError) -> tuple[int, list[dict], list[dict]]:
    return exc.status, exc.errors, exc.warnings


class _Worker:
    def __init__(self, context: object) -> None:
        ctx = multiprocessing.get_context("fork")  # the copy inherits the loaded dictionary: no reload
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, context, os.getpid()), daemon=True,
                                   name="mms-compute")
        self.process.start()
        child.close()
        self.pid = self.process.pid or 0
        self.started_rss = 0

    def kill(self) -> None:
        try:
            self.process.kill()
            self.process.join(timeout=5)
        finally:
            self.conn.close()

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.process.join(timeout=2)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout=5)
        self.conn.close()


class ComputePool:
    """`run(fn, *args)` on a worker process; 503 when saturated or past the deadline."""

    def __init__(self, workers: int, queue_size: int, timeout: float, context: object = None,
                 max_rss_growth: int = 128 * 2**20) -> None:
        self.workers = max(1, workers)
        self.timeout = timeout
        self.context = context
        self.max_rss_growth = max_rss_growth
        self._slots = threading.BoundedSemaphore(self.workers + max(0, queue_size))
        self._idle: queue.LifoQueue[_Worker | None] = queue.LifoQueue()
        for _ in range(self.workers):
            self._idle.put(None)  # forked on first use (never in a process that only imports the app)
        self._all: set[_Worker] = set()
        self._lock = threading.Lock()
        self._closed = False
        self.killed = 0  # workers killed at the deadline (tests and logs)

    def start(self) -> None:
        """Fork every worker now (a server process calls it at start, while it has one thread)."""
        waiting = []
        while True:
            try:
                waiting.append(self._idle.get_nowait())
            except queue.Empty:
                break
        for worker in waiting:
            self._idle.put(worker if worker is not None else self._spawn(None))

    def run(self, fn: Callable[..., T], *args: object) -> T:
        """fn(context, *args) on a worker; fn must be a module-level function, args picklable."""
        if not self._slots.acquire(blocking=False):
            raise ApiError.one(503, "the server is busy; try again shortly", code="busy")
        deadline = time.monotonic() + self.timeout
        try:
            try:
                worker = self._idle.get(timeout=max(0.0, self.timeout))
            except queue.Empty:
                raise self._overrun() from None
            worker = worker if worker is not None and worker.process.is_alive() else self._spawn(worker)
            keep: _Worker | None = worker
            try:
                return self._call(worker, fn, args, deadline)
            except _WorkerLostError:
                keep = None
                raise
            finally:
                self._idle.put(self._recycle(keep))
        finally:
            self._slots.release()

    def _call(self, worker: _Worker, fn: Callable[..., T], args: tuple, deadline: float) -> T:
        try:
            worker.conn.send((fn, args))
            ready = worker.conn.poll(max(0.0, deadline - time.monotonic()))
            if ready:
                kind, value = worker.conn.recv()
        except (EOFError, OSError, BrokenPipeError):
            self._discard(worker)
            log.error("compute worker %s died during a task", worker.pid)
            raise _WorkerLostError(ApiError.one(503, "the computation was lost (its worker died); try again",
                                           code="worker-lost")) from None
        if not ready:
            self._discard(worker)
            self.killed += 1
            log.warning("compute worker %s killed at the %g s deadline", worker.pid, self.timeout)
            raise _WorkerLostError(self._overrun())
        if kind == "ok":
            return value
        if kind == "api":
            status, errors, warnings = value
            raise ApiError(status, errors, warnings)
        raise RuntimeError(f"engine task {getattr(fn, '__name__', fn)} failed: {value}")

    def _overrun(self) -> ApiError:
        return ApiError.one(503, f"the request took longer than {self.timeout:g} s", code="timeout",
                            hint="send a shorter MMS, or a lower fps")

    def _spawn(self, dead: _Worker | None) -> _Worker:
        if dead is not None:
            self._discard(dead)
        worker = _Worker(self.context)
        worker.started_rss = _rss(worker.pid)
        with self._lock:
            self._all.add(worker)
            if self._closed:
                self._all.discard(worker)
                worker.stop()
                raise ApiError.one(503, "the server is stopping", code="busy")
        return worker

    def _recycle(self, worker: _Worker | None) -> _Worker | None:
        """The worker back to the idle list, or None (a fresh one later) when it grew too big."""
        if worker is None:
            return None
        if _rss(worker.pid) - worker.started_rss > self.max_rss_growth:
            with self._lock:
                self._all.discard(worker)
            worker.stop()
            return None
        return worker

    def _discard(self, worker: _Worker) -> None:
        with self._lock:
            self._all.discard(worker)
        worker.kill()

    def pids(self) -> list[int]:
        with self._lock:
            return [w.pid for w in self._all]

    def close(self) -> None:
        with self._lock:
            self._closed = True
            workers, self._all = list(self._all), set()
        for w in workers:
            w.stop()


class _WorkerLostError(ApiError):
    """The worker is gone (killed at the deadline, or it died): answered as the wrapped error."""

    def __init__(self, error: ApiError) -> None:
        super().__init__(error.status, error.errors, error.warnings)
