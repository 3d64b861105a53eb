"""Per-row work of `realize` kept between calls, so that an edit re-does only the rows it changed.

A row's recording retimed onto its output frames depends only on its gloss (the clip), its start and
end, its first and last frame and the frame rate: that is the key, and the value (rotations, root,
face, clip positions) is the same whether it was computed now or on an earlier call (realize
samples every row on its own clip, never in a batch whose other rows could change the arithmetic).
The cache belongs to one dictionary (it is emptied when used with another), holds at most
`max_bytes` of arrays (least recently used go first) and is not thread-safe: one per process,
owned by whoever calls realize (the server's engine), never global.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Hashable

import numpy as np

from ..dictionary.base import Dictionary


class RowCache:
    ENTRY_BYTES = 0  # counted per entry besides its arrays (a subclass with many small ones: its keys)

    def __init__(self, max_bytes: int = 32 * 2**20) -> None:
        self.max_bytes = max_bytes
        self.bytes = 0
        self.hits = 0
        self.misses = 0
        self._items: OrderedDict[Hashable, tuple[np.ndarray, ...]] = OrderedDict()
        self._dictionary: Dictionary | None = None

    def __len__(self) -> int:
        return len(self._items)

    def bind(self, dictionary: Dictionary) -> None:
        """Use the cache for `dictionary`'s clips (what it held for another one goes)."""
        if dictionary is not self._dictionary:
            self._items.clear()
            self.bytes = 0
            self._dictionary = dictionary

    def get(self, key: Hashable) -> tuple[np.ndarray, ...] | None:
        value = self._items.get(key)
        if value is None:
            self.misses += 1
            return None
        self._items.move_to_end(key)
        self.hits += 1
        return value

    def put(self, key: Hashable, value: tuple[np.ndarray, ...]) -> None:
        """Keep `value` (its arrays become read-only: a hit hands out the same ones)."""
        size = self._size(value)
        if size > self.max_bytes:
            return
        for a in value:
            a.setflags(write=False)
        old = self._items.pop(key, None)
        if old is not None:
            self.bytes -= self._size(old)
        self._items[key] = value
        self.bytes += size
        while self.bytes > self.max_bytes:
            _, dropped = self._items.popitem(last=False)
            self.bytes -= self._size(dropped)

    def _size(self, value: tuple[np.ndarray, ...]) -> int:
        return sum(a.nbytes for a in value) + self.ENTRY_BYTES
