"""A Lexicon from a plain table (gloss -> frames), and 'did you mean' for any Lexicon."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping

from ..gloss import GlossRef, Lexicon, Nominal


class TableLexicon:
    """Nominal lengths from a mapping {gloss text or GlossRef: frame count} at one frame rate."""

    def __init__(self, frames: Mapping[str | GlossRef, int], fps: float = 60.0) -> None:
        self._nominal = {(g if isinstance(g, GlossRef) else GlossRef.parse(g)): Nominal(int(n), fps)
                         for g, n in frames.items()}

    def nominal(self, gloss: GlossRef) -> Nominal | None:
        return self._nominal.get(gloss)

    def glosses(self) -> list[GlossRef]:
        return sorted(self._nominal)


def nearest_glosses(lexicon: Lexicon, gloss: GlossRef, known: Iterable[GlossRef] | None = None,
                    n: int = 3) -> list[GlossRef]:
    """Closest known glosses by spelling, same class first (the Dictionary's own method when it has one)."""
    nearest = getattr(lexicon, "nearest", None)
    if callable(nearest):
        return list(nearest(gloss, n))
    pool = list(known if known is not None else lexicon.glosses())
    by_text = {str(g): g for g in pool}
    same = [str(g) for g in pool if g.cls == gloss.cls]
    hits = difflib.get_close_matches(str(gloss), same, n=n, cutoff=0.5)
    others = difflib.get_close_matches(str(gloss), list(by_text), n=n, cutoff=0.5)
    hits += [h for h in others if h not in hits]
    return [by_text[h] for h in hits[:n]]
