"""What a caption shows for a row: one rule for the player's caption, the burned-in subtitles and
the WebVTT file. A row is captioned with its gloss as written unless it is a hold (nothing new is
signed), has no gloss, or lasts no time. The animation's rows carry the result (`caption`), so the
web shows it without a rule of its own."""

from __future__ import annotations

from collections.abc import Mapping


def caption_text(row: Mapping[str, object]) -> str | None:
    """The caption of one row (a mapping with gloss, start, end, hold), or None for no caption."""
    gloss = str(row.get("gloss") or "").strip()
    start, end = float(row.get("start", 0.0) or 0.0), float(row.get("end", 0.0) or 0.0)
    if row.get("hold") or not gloss or end <= start:
        return None
    return gloss
