"""Gloss references (`fa:A`, `num:5`, `INDEX`) and what the planner needs to know of a dictionary."""

from __future__ import annotations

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
