"""What a caption shows for a row: one rule for the player's caption, the burned-in subtitles and
the WebVTT file. A row is captioned with its gloss as written unless it is a hold (nothing new is
signed), has no gloss, or lasts no time; a hold row during which an arm signs a gloss of its own
(`domarm` / `ndomarm`, the row's `arms`) is captioned with that gloss. The animation's rows carry the
result (`caption`), so the web shows it without a rule of its own."""

from __future__ import annotations

from collections.abc import Mapping


def caption_text(row: Mapping[str, object]) -> str | None:
    """The caption of one row (a mapping with gloss, start, end, hold), or None for no caption."""
    gloss = str(row.get("gloss") or "").strip()
    start, end = float(row.get("start", 0.0) or 0.0), float(row.get("end", 0.0) or 0.0)
    if end <= start:
        return None
    if row.get("hold"):
        arms = row.get("arms") or []
        signed = [str(a.get("gloss") or "").strip() for a in arms
                  if isinstance(a, Mapping) and not a.get("hold")]
        return " + ".join(g for g in signed if g) or None
    return gloss or None
