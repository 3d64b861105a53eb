"""What a caption shows for a row: one rule for the player's caption, the burned-in subtitles and
the WebVTT file. A row is captioned with its gloss as the user reads it, without the dictionary
class (`num:5` -> `5`, `fa:A` -> `A`), unless it is a gesture (class `gest`, e.g. the rest pose
`gest:PAUSENPOSITION`: no word), has no gloss, or lasts no time. A hold row signs nothing new and has
no caption, unless an arm signs a gloss of its own during it (`domarm` / `ndomarm`, the row's `arms`):
then it is captioned with that gloss. The animation's rows carry the result (`caption`), so the web
shows it without a rule of its own."""

from __future__ import annotations

from collections.abc import Mapping

from .gloss import GlossRef

UNCAPTIONED_CLASSES = frozenset({"gest"})  # gestures, not words


def caption_text(row: Mapping[str, object]) -> str | None:
    """The caption of one row (a mapping with gloss, start, end, hold), or None for no caption."""
    gloss = str(row.get("gloss") or "").strip()
    start, end = float(row.get("start", 0.0) or 0.0), float(row.get("end", 0.0) or 0.0)
    if end <= start:
        return None
    if row.get("hold"):
        arms = row.get("arms") or []
        signed = [_word(str(a.get("gloss") or "")) for a in arms
                  if isinstance(a, Mapping) and not a.get("hold")]
        return " + ".join(g for g in signed if g) or None
    return _word(gloss)


def _word(gloss: str) -> str | None:
    """A gloss as the user reads it: without its class; None for no gloss or a gesture."""
    gloss = gloss.strip()
    if not gloss:
        return None
    ref = GlossRef.parse(gloss)
    return None if ref.cls in UNCAPTIONED_CLASSES else ref.name
