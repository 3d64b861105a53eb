"""Pieces of a realisation kept between calls, keyed by the content they were computed from.

An edit of one row changes the frames of that row and what reaches them (its gaps, the guards' runs
next to it); the rest of the timeline is computed from the same numbers as before. The stages that
work gap by gap or run by run (transitions.py, limits.py, contact.py) look each piece up under a
key made of everything it reads: the digest of its input frames (`digest`, SHA-1 of the bytes) and
its parameters. A hit hands back the very arrays computed earlier from identical inputs, so the
result is the same with or without the cache (tests/test_realize_pieces.py compares them). A stage
input that is not local (e.g. the set of joints the transitions animate, the hinge axes measured on
every played frame) goes into every piece's key: when it changes, every piece is computed again.

Like `RowCache` (whose bounded LRU store it reuses) it belongs to one dictionary, is owned by the
caller (the server's engine, one per compute worker), is not thread-safe and holds at most
`max_bytes` of arrays. It also keeps the `Rig` of the dictionary's skeleton (its body's solids are
built from the rest pose, a few milliseconds per realisation otherwise).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Hashable, Iterable

import numpy as np

from ..dictionary.base import Dictionary
from .rig import Rig
from .rowcache import RowCache


def digest(*arrays: np.ndarray) -> bytes:
    """SHA-1 of the arrays' shapes, dtypes and bytes (a key part for content-keyed pieces)."""
    h = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.data)
    return h.digest()


class PieceCache(RowCache):
    # a key (a digest, a few numbers) and the dict and tuple holding it: what a small piece (a frame's
    # three overlap depths) costs besides its array, so that `max_bytes` bounds the memory really used
    ENTRY_BYTES = 512

    def __init__(self, max_bytes: int = 32 * 2**20) -> None:
        super().__init__(max_bytes)
        self._rig: Rig | None = None

    def bind(self, dictionary: Dictionary) -> None:
        if dictionary is not self._dictionary:
            self._rig = None
        super().bind(dictionary)

    def get_many(self, keys: list[Hashable], compute: Callable[[list[int]], Iterable[tuple[np.ndarray, ...]]]
                 ) -> list[tuple[np.ndarray, ...]]:
        """The values kept under `keys`, in order; those not kept are computed together, by
        compute(the indices of their keys) -> their values in that order, and kept."""
        found = [self.get(k) for k in keys]
        todo = [i for i, v in enumerate(found) if v is None]
        if todo:
            for i, value in zip(todo, compute(todo), strict=True):
                self.put(keys[i], value)
                found[i] = value
        return found  # type: ignore[return-value]  (none is None now)

    def rig(self, dictionary: Dictionary) -> Rig:
        """The Rig of `dictionary`'s skeleton, built once (binds the cache to the dictionary)."""
        self.bind(dictionary)
        if self._rig is None:
            self._rig = Rig(dictionary.skeleton)
        return self._rig
