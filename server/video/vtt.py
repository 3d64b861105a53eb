"""WebVTT subtitles: one cue per captioned row (converter/captions.py: holds show nothing new)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from converter.captions import caption_text


def _stamp(t: float) -> str:
    ms = max(0, int(round(t * 1000)))
    h, rest = divmod(ms, 3_600_000)
    m, rest = divmod(rest, 60_000)
    s, ms = divmod(rest, 1000)
    return f"{h:02d}:{m:02d}:{s:02d}.{ms:03d}"


def webvtt(rows: Iterable[Mapping[str, object]]) -> str:
    lines = ["WEBVTT", ""]
    n = 0
    for row in rows:
        gloss = caption_text(row)
        if gloss is None:
            continue
        start, end = float(row.get("start", 0.0)), float(row.get("end", 0.0))
        n += 1
        text = gloss.replace("-->", "->").replace("\n", " ")
        lines += [str(n), f"{_stamp(start)} --> {_stamp(end)}", text, ""]
    return "\n".join(lines)
