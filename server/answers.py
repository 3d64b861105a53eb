"""Answers kept for identical requests: a page with a widget asks the same `/api/realize` as every
other visitor of that page, and the answer is a pure function of the request (the MMS bytes, the
options; the dictionary and the avatar are fixed for the server's lifetime). A bounded LRU keyed by
the request's content (SHA-256 of the MMS) and its parsed options; only successful answers are kept.

No ETag or Cache-Control: the requests are POSTs, which HTTP caches do not reuse; the saving is the
server's planning and realising (docs/api.md).
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import TypeVar

from flask import current_app, request

MAX_ENTRIES = 256
MAX_BYTES = 64 * 1024 * 1024  # of answer bodies, all entries together
T = TypeVar("T")


class AnswerCache:
    """LRU of (body bytes, extra) answers, bounded in entries and in bytes of bodies."""

    def __init__(self, max_entries: int = MAX_ENTRIES, max_bytes: int = MAX_BYTES) -> None:
        self.max_entries = max_entries
        self.max_bytes = max_bytes
        self._items: OrderedDict[Hashable, tuple[bytes, object]] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._items)

    def get_or_make(self, key: Hashable, make: Callable[[], tuple[bytes, T]]) -> tuple[bytes, T]:
        """The answer kept for `key`, else `make()`'s (kept when it fits; an exception is not kept).
        Two identical requests at once may both compute: the second answer replaces the first."""
        with self._lock:
            hit = self._items.get(key)
            if hit is not None:
                self._items.move_to_end(key)
                self.hits += 1
                return hit  # type: ignore[return-value]
            self.misses += 1
        answer = make()
        body = answer[0]
        if len(body) <= self.max_bytes // 4:  # one answer never pushes most of the others out
            with self._lock:
                old = self._items.pop(key, None)
                if old is not None:
                    self._bytes -= len(old[0])
                self._items[key] = answer
                self._bytes += len(body)
                while len(self._items) > self.max_entries or self._bytes > self.max_bytes:
                    _, (dropped, _) = self._items.popitem(last=False)
                    self._bytes -= len(dropped)
        return answer


def request_key(route: str, data: bytes, *options: Hashable) -> tuple:
    """A key for a request's answer: the route, the MMS's digest and the parsed options."""
    return (route, hashlib.sha256(data).digest(), len(data), *options)


def answers() -> AnswerCache:
    """The app's cache (made on first use)."""
    return current_app.extensions.setdefault("mms_answers", AnswerCache())


def kept(make: Callable[[], tuple[bytes, T]], data: bytes, *options: Hashable,
         keep: bool = True) -> tuple[bytes, T]:
    """This request's answer (route, MMS `data`, parsed `options`): the kept one, else `make()`'s.
    keep=False: always made (answers that depend on more than the key, such as a user's avatar)."""
    if not keep:
        return make()
    return answers().get_or_make(request_key(request.path, data, *options), make)
