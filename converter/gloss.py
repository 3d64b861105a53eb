"""Gloss references (`fa:A`, `num:5`, `INDEX`) and what the planner needs to know of a dictionary."""

from __future__ import annotations

import difflib
import heapq
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

DEFAULT_CLASS = "signs"
HOLD = "<HOLD>"


@dataclass(frozen=True, order=True)
class GlossRef:
    """A gloss-ID with its class. Data, never a file path."""

    cls: str
    name: str

    @classmethod
    def parse(cls, text: str) -> GlossRef:
        text = text.strip()
        head, sep, tail = text.partition(":")
        if sep and head and tail and head.replace("-", "").replace("_", "").isalnum():
            return cls(head, tail)
        return cls(DEFAULT_CLASS, text)

    def __str__(self) -> str:
        return self.name if self.cls == DEFAULT_CLASS else f"{self.cls}:{self.name}"


@dataclass(frozen=True)
class Nominal:
    """A recorded clip's length: `frames` samples at `fps` (duration = (frames - 1) / fps)."""

    frames: int
    fps: float

    @property
    def duration(self) -> float:
        return (self.frames - 1) / self.fps


class Lexicon(Protocol):
    """What planning needs from a dictionary: nominal lengths, and the known glosses for hints."""

    def nominal(self, gloss: GlossRef) -> Nominal | None: ...

    def glosses(self) -> Iterable[GlossRef]: ...


class GlossMatcher:
    """'Did you mean' over a fixed pool of glosses: difflib's similarity (`get_close_matches`), with its
    cheap upper bound (the characters two spellings share) computed for the whole pool in one array
    operation, so only plausible glosses get the costly comparison. Build once, ask many times."""

    def __init__(self, pool: Iterable[GlossRef]) -> None:
        self.by_text = {str(g): g for g in pool}
        self.texts = list(self.by_text)
        self.classes = [g.cls for g in self.by_text.values()]
        chars = sorted(set("".join(self.texts)))
        self.index = {ch: k for k, ch in enumerate(chars)}  # column len(chars): characters no gloss has
        self.counts = np.zeros((len(self.texts), len(chars) + 1), dtype=np.int32)
        for i, t in enumerate(self.texts):
            for ch, k in Counter(t).items():
                self.counts[i, self.index[ch]] = k
        self.lengths = np.array([len(t) for t in self.texts], dtype=np.int64)

    def closest(self, gloss: GlossRef, n: int = 3, cutoff: float = 0.5) -> list[GlossRef]:
        """The `n` glosses spelled most like `gloss` (similarity >= cutoff), same class first."""
        word = str(gloss)
        if not self.texts:
            return []
        mine = np.zeros(self.counts.shape[1], dtype=np.int32)
        for ch, k in Counter(word).items():
            mine[self.index.get(ch, -1)] += k
        total = self.lengths + len(word)
        shared = np.minimum(self.counts, mine).sum(axis=1)
        quick = np.where(total > 0, 2.0 * shared / np.maximum(total, 1), 1.0)  # difflib's quick_ratio
        matcher = difflib.SequenceMatcher()
        matcher.set_seq2(word)
        scored: list[tuple[float, str, bool]] = []
        for i in np.flatnonzero(quick >= cutoff).tolist():
            matcher.set_seq1(self.texts[i])
            score = matcher.ratio()
            if score >= cutoff:
                scored.append((score, self.texts[i], self.classes[i] == gloss.cls))
        same = heapq.nlargest(n, [(r, x) for r, x, same_cls in scored if same_cls])
        hits = [x for _, x in same]
        hits += [x for _, x in heapq.nlargest(n, [(r, x) for r, x, _ in scored]) if x not in hits]
        return [self.by_text[h] for h in hits[:n]]


def closest_glosses(gloss: GlossRef, pool: Iterable[GlossRef], n: int = 3) -> list[GlossRef]:
    """The glosses of `pool` closest to `gloss` by spelling, same class first (for 'did you mean')."""
    return GlossMatcher(pool).closest(gloss, n)
