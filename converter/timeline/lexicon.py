"""A Lexicon from a plain table (gloss -> frames)."""

from __future__ import annotations

from collections.abc import Mapping

from ..gloss import GlossRef, Nominal


class TableLexicon:
    """Nominal lengths from a mapping {gloss text or GlossRef: frame count} at one frame rate."""

    def __init__(self, frames: Mapping[str | GlossRef, int], fps: float = 60.0) -> None:
        self._nominal = {(g if isinstance(g, GlossRef) else GlossRef.parse(g)): Nominal(int(n), fps)
                         for g, n in frames.items()}

    def nominal(self, gloss: GlossRef) -> Nominal | None:
        return self._nominal.get(gloss)

    def glosses(self) -> list[GlossRef]:
        return sorted(self._nominal)
