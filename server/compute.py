"""A bounded pool for engine work: a few realisations at once, a short queue, a deadline per request."""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from typing import TypeVar

from .errors import ApiError

T = TypeVar("T")


class ComputePool:
    def __init__(self, workers: int, queue: int, timeout: float) -> None:
        self._executor = ThreadPoolExecutor(max_workers=max(1, workers), thread_name_prefix="mms-compute")
        self._slots = threading.BoundedSemaphore(max(1, workers) + max(0, queue))
        self.timeout = timeout

    def run(self, fn: Callable[[], T]) -> T:
        """fn() on a worker; 503 when the server is saturated or fn overruns the deadline."""
        if not self._slots.acquire(blocking=False):
            raise ApiError.one(503, "the server is busy; try again shortly", code="busy")
        try:
            future = self._executor.submit(fn)
        except BaseException:
            self._slots.release()
            raise
        future.add_done_callback(lambda _f: self._slots.release())
        try:
            return future.result(timeout=self.timeout)
        except FutureTimeout:
            future.cancel()
            raise ApiError.one(503, f"the request took longer than {self.timeout:g} s", code="timeout",
                               hint="send a shorter MMS, or a lower fps") from None

    def close(self) -> None:
        self._executor.shutdown(wait=False, cancel_futures=True)
