"""Gloss references (`fa:A`, `num:5`, `INDEX`) and what the planner needs to know of a dictionary."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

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


def closest_glosses(gloss: GlossRef, pool: Iterable[GlossRef], n: int = 3) -> list[GlossRef]:
    """The glosses of `pool` closest to `gloss` by spelling, same class first (for 'did you mean')."""
    by_text = {str(g): g for g in pool}
    same = [t for t, g in by_text.items() if g.cls == gloss.cls]
    hits = difflib.get_close_matches(str(gloss), same, n=n, cutoff=0.5)
    others = difflib.get_close_matches(str(gloss), list(by_text), n=n, cutoff=0.5)
    hits += [h for h in others if h not in hits]
    return [by_text[h] for h in hits[:n]]
