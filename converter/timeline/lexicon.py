"""A Lexicon from a plain table (gloss -> frames), and 'did you mean' for any Lexicon."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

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


def bvh_folder_nominals(folder: str | Path) -> TableLexicon:
    """Nominal lengths of a `<class>/<GLOSS>.bvh` folder from the BVH headers only (`Frames:` and
    `Frame Time:`), without reading any motion: enough to check and plan an MMS."""
    root = Path(folder)
    frames: dict[GlossRef, int] = {}
    rates: list[float] = []
    for path in sorted(root.glob("*/*.[bB][vV][hH]")):
        head = _bvh_head(path)
        n = re.search(r"^\s*Frames:\s*(\d+)", head, re.M)
        t = re.search(r"^\s*Frame Time:\s*([0-9.eE+-]+)", head, re.M)
        if not n or not t or float(t.group(1)) <= 0:
            continue
        cls = path.parent.name
        frames[GlossRef(cls, path.stem)] = int(n.group(1))
        rates.append(1.0 / float(t.group(1)))
    fps = float(np.median(rates)) if rates else 60.0
    return TableLexicon(frames, round(fps) if abs(fps - round(fps)) < 0.01 else fps)


def _bvh_head(path: Path) -> str:
    """The text up to the first motion line (headers are small; clips can be large)."""
    with path.open("r", encoding="utf-8", errors="replace") as f:
        lines = []
        for line in f:
            lines.append(line)
            if line.lstrip().startswith("Frame Time"):
                break
        return "".join(lines)
