"""Giving freed heap back to the system: glibc keeps what a big request freed (per thread arena) and the
process would hold its peak for good; malloc_trim returns it. A no-op where there is no glibc."""

from __future__ import annotations

import ctypes
import ctypes.util
import threading
import time

try:
    _malloc_trim = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").malloc_trim
except (OSError, AttributeError):
    _malloc_trim = None

_lock = threading.Lock()
_last = [0.0]


def trim(min_interval: float = 0.0) -> None:
    """malloc_trim(0), at most once per `min_interval` seconds in this process."""
    if _malloc_trim is None:
        return
    now = time.monotonic()
    with _lock:
        if now - _last[0] < min_interval:
            return
        _last[0] = now
    _malloc_trim(0)
