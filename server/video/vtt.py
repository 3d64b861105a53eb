"""WebVTT subtitles: one cue per row that plays a gloss (holds show nothing new)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping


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
        gloss = str(row.get("gloss") or "").strip()
        start, end = float(row.get("start", 0.0)), float(row.get("end", 0.0))
        if row.get("hold") or not gloss or end <= start:
            continue
        n += 1
        text = gloss.replace("-->", "->").replace("\n", " ")
        lines += [str(n), f"{_stamp(start)} --> {_stamp(end)}", text, ""]
    return "\n".join(lines)
