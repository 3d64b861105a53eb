"""Non-manual spans: consecutive rows with the same value of a channel form one span, with one onset
and one offset (docs/realization.md, "Non-manual signals").

A span is fully on from its first row's start to its last row's end, gaps between its rows
included; it rises during the RAMP seconds before and falls during the RAMP seconds after, by the
minimum-jerk weight (no step in value, velocity or acceleration). Non-manual markers lead the
manual sign a little, so the rise sits before the first row rather than inside it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ..mms.nonmanual import BY_NAME, CHANNELS, Number, default_of
from ..realize.transitions import minimum_jerk

RAMP = 0.15  # s: onset and offset


@dataclass(frozen=True, eq=False)
class Envelope:
    """A span's weight where it is on: `weight` (n,) at `at` (n,), indices into the frames edited."""

    at: np.ndarray
    weight: np.ndarray

    def dense(self, frames: int) -> np.ndarray:
        out = np.zeros(frames)
        out[self.at] = self.weight
        return out


@dataclass(frozen=True)
class Span:
    channel: str  # one of converter.mms.nonmanual.CHANNELS
    value: tuple  # what the channel does (equal values of consecutive rows merge)
    start: float  # s: the first row's start (fully on from here) ...
    end: float  # ... to the last row's end
    rows: tuple[int, ...]  # the MMS rows it spans

    @property
    def label(self) -> str:
        return channel_label(self.channel, self.value)

    def to_dict(self) -> dict[str, object]:
        return {"channel": self.channel, "value": self.label, "start": round(self.start, 6),
                "end": round(self.end, 6), "ramp": RAMP, "rows": list(self.rows)}

    def envelope(self, times: np.ndarray, ramp: float = RAMP) -> np.ndarray:
        """0..1 at `times` (s): minimum-jerk rise on [start - ramp, start], 1 to end, fall by end + ramp."""
        up = np.clip((times - (self.start - ramp)) / ramp, 0.0, 1.0)
        down = np.clip(((self.end + ramp) - times) / ramp, 0.0, 1.0)
        return minimum_jerk(np.minimum(up, down))

    def envelope_at(self, times: np.ndarray, ramp: float = RAMP) -> Envelope:
        """The envelope where it is not 0, at sorted `times`: what the layers loop over."""
        a, b = np.searchsorted(times, [self.start - ramp, self.end + ramp], side="right")
        at = np.arange(a, b)
        e = self.envelope(times[at], ramp)
        keep = e > 0
        return Envelope(at[keep], e[keep])

    def frames(self, fps: float, total: int, ramp: float = RAMP) -> np.ndarray:
        """Output frames (k / fps) the span touches, within 0..total - 1."""
        first = max(0, int(np.floor((self.start - ramp) * fps)))
        last = min(total - 1, int(np.ceil((self.end + ramp) * fps)))
        return np.arange(first, last + 1)


def channel_label(channel: str, value: tuple) -> str:
    """What the span does, as a reader would write it (`shake 0.2 rad 2.5 Hz`, `happy 0.6`)."""
    if channel == "emotion":
        return f"{value[0]} {value[1]:g}"
    if channel == "head":
        return f"{value[0]} {value[1]:g} rad {value[2]:g} Hz"
    if channel == "gaze":
        return value[0] if value[0] != "angles" else f"x {value[1]:g} y {value[2]:g} rad"
    if channel == "hips":
        reloc, rot = value
        return f"reloc {', '.join(f'{v:g}' for v in reloc)} cm; rot {', '.join(f'{v:g}' for v in rot)} rad"
    return str(value[0])


def _number(cells: Mapping[str, object], name: str, qualified: str | None) -> float:
    spec = BY_NAME[name]
    assert isinstance(spec, Number)
    v = cells.get(name)
    d = default_of(spec, qualified)
    return float(v) if v is not None else float(d if d is not None else 0.0)


def channel_values(cells: Mapping[str, object]) -> dict[str, tuple]:
    """A row's filled non-manual cells (`MmsRow.nonmanuals`) by channel, defaults filled in."""
    out: dict[str, tuple] = {}
    if "emotion" in cells:
        out["emotion"] = (cells["emotion"], _number(cells, "emotionintensity", str(cells["emotion"])))
    for name in ("brows", "eyes", "mouth"):
        if name in cells:
            out[name] = (cells[name],)
    if "head" in cells:
        h = str(cells["head"])
        out["head"] = (h, _number(cells, "headamplitude", h), _number(cells, "headrate", h))
    if "gaze" in cells:
        out["gaze"] = (cells["gaze"],)
    elif "gazex" in cells or "gazey" in cells:
        out["gaze"] = ("angles", _number(cells, "gazex", None), _number(cells, "gazey", None))
    if "hipreloc" in cells or "hiprot" in cells:
        zero = (0.0, 0.0, 0.0)
        out["hips"] = (tuple(cells.get("hipreloc", zero)), tuple(cells.get("hiprot", zero)))
    return out


def build_spans(rows: Iterable[object]) -> list[Span]:
    """Spans of planned rows or annotations (anything with row, start, end and nonmanuals); the
    parts of a compound are one row. Rows in time order; a row without the channel ends its span."""
    by_row: dict[int, list] = {}
    for r in rows:
        entry = by_row.get(r.row)  # type: ignore[attr-defined]
        cells = dict(r.nonmanuals)  # type: ignore[attr-defined]
        if entry is None:
            by_row[r.row] = [r.start, r.end, cells]  # type: ignore[attr-defined]
        else:
            entry[0], entry[1] = min(entry[0], r.start), max(entry[1], r.end)  # type: ignore[attr-defined]
    ordered = sorted(by_row.items(), key=lambda kv: (kv[1][0], kv[0]))
    spans: list[Span] = []
    open_: dict[str, Span] = {}
    for row, (start, end, cells) in ordered:
        values = channel_values(cells)
        for ch in CHANNELS:
            cur = open_.get(ch)
            v = values.get(ch)
            if cur is not None and v == cur.value:
                open_[ch] = Span(ch, v, cur.start, max(cur.end, end), cur.rows + (row,))
                continue
            if cur is not None:
                spans.append(cur)
                del open_[ch]
            if v is not None:
                open_[ch] = Span(ch, v, start, end, (row,))
    spans.extend(open_.values())
    return sorted(spans, key=lambda s: (s.start, CHANNELS.index(s.channel)))
