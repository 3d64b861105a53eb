"""Lexicons for the MMS reader/planner tests: a fixed table for the project's examples (no
shared folder needed), and the upstream reference dictionary's nominal lengths."""

from __future__ import annotations

from pathlib import Path

from converter.dictionary.bvh_folder import load_bvh_folder
from converter.gloss import GlossRef
from converter.timeline.lexicon import TableLexicon

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

# Frame counts at 60 fps (the upstream reference dictionary's for the glosses it shares).
EXAMPLE_FRAMES: dict[str, int] = {
    "INDEX": 49, "NICHT": 61, "HAUS": 73, "gest:PAUSENPOSITION": 31, "fa:A": 35, "fa:B": 44, "fa:C": 42,
    "num:1": 39, "num:5": 38, "num:7": 37, "num:9": 46, "num-ord:3": 52,
}


def example_lexicon() -> TableLexicon:
    return TableLexicon(EXAMPLE_FRAMES)


def reference_lexicon(shared: Path, extra: dict[str, int] | None = None) -> TableLexicon:
    """The upstream dictionary's nominal lengths (`Frames:` of each <class>/<GLOSS>.bvh), plus extras."""
    ref = load_bvh_folder(shared / "reference" / "upstream" / "dictionary")
    frames: dict[str | GlossRef, int] = {g: ref.nominal(g).frames for g in ref.glosses()}
    frames.update(extra or {})
    return TableLexicon(frames, fps=60.0)
