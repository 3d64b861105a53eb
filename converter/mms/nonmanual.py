"""The non-manual columns: this project's extension of the MMS (docs/mms-format.md, "Non-manual
extension"), as data in one place: names, allowed values, bounds, defaults, what qualifies what,
and which cells may not be filled together. The reader validates with it, `check` prints it, and
the editor reads the same table (`nonmanual_schema()`, part of the MMS schema that
scripts/mms_schema.py writes to web/src/generated/mms-schema.json; a test keeps the copy equal).

Parsed values per row (`MmsRow.nonmanuals`): choices as their canonical lower-case word, numbers as
floats, vectors (hipreloc, hiprot) as (x, y, z) tuples; only filled cells appear.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .collect import RowContext
from .columns import MAX_ANGLE
from .values import inflection_groups, numbers

EXTENSION_VERSION = "1.0"
MAX_HIP_CM = 30.0  # a hip shift beyond this cannot keep both feet on the floor


@dataclass(frozen=True)
class Choice:
    """A word from a closed list (case-insensitive)."""

    name: str
    values: tuple[str, ...]
    help: str


@dataclass(frozen=True)
class Number:
    """A number; `of` names the choice it qualifies (it needs that cell filled), `default` is used
    when it is empty (by the qualified value when a mapping)."""

    name: str
    lo: float
    hi: float
    unit: str
    help: str
    of: str | None = None
    default: float | Mapping[str, float] | None = None


@dataclass(frozen=True)
class Vector:
    """x, y, z columns filled all together or not at all (like upstream's inflection groups)."""

    name: str  # the group; its columns are name + x / y / z
    lo: float
    hi: float
    unit: str
    help: str
    inflection: bool = True  # skipped, like upstream's groups, by "without inflection"
    axes: tuple[str, ...] = field(default=("x", "y", "z"))

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(self.name + a for a in self.axes)


EMOTIONS = ("neutral", "happy", "sad", "angry", "surprised", "fearful", "disgusted")
GAZE_TARGETS = ("addressee", "domhand", "ndomhand", "left", "right", "up", "down")

SPEC: tuple[Choice | Number | Vector, ...] = (
    Choice("emotion", EMOTIONS, "facial expression of an emotion (FACS prototype)"),
    Number("emotionintensity", 0.0, 1.0, "fraction", "how strongly the emotion shows", of="emotion",
           default=1.0),
    Choice("brows", ("raise", "furrow"), "raise (yes/no question, topic), furrow (wh-question, negation)"),
    Choice("eyes", ("wide", "squint", "closed"), "eye aperture"),
    Choice("mouth", ("open", "puff", "pursed", "funnel", "pressed", "tongue"), "mouth gesture"),
    Choice("head", ("nod", "shake"), "head movement, oscillating over the span"),
    Number("headamplitude", 0.0, 0.6, "rad", "peak angle of a nod or shake", of="head",
           default={"nod": 0.12, "shake": 0.2}),
    Number("headrate", 0.5, 6.0, "Hz", "cycles per second of a nod or shake", of="head",
           default={"nod": 2.0, "shake": 2.5}),
    Choice("gaze", GAZE_TARGETS, "where the eyes look"),
    Number("gazex", -1.5, 1.5, "rad", "gaze angle to the signer's left (negative: right) from the chest"),
    Number("gazey", -1.0, 1.0, "rad", "gaze angle up (negative: down) from the chest"),
    Vector("hipreloc", -MAX_HIP_CM, MAX_HIP_CM, "cm", "hip shift in the pelvis frame, feet planted"),
    Vector("hiprot", -MAX_ANGLE, MAX_ANGLE, "rad", "hip turn in the pelvis frame (Euler ZXY), feet planted"),
)

# Cells that may not be filled in the same row: (column, value or None = any value) pairs.
CONFLICTS: tuple[tuple[tuple[str, str | None], tuple[str, str | None], str], ...] = (
    (("gaze", None), ("gazex", None), "gaze names a target and gazex gives an angle: use one of them"),
    (("gaze", None), ("gazey", None), "gaze names a target and gazey gives an angle: use one of them"),
    (("eyes", "closed"), ("gaze", None), "closed eyes cannot look anywhere"),
    (("eyes", "closed"), ("gazex", None), "closed eyes cannot look anywhere"),
    (("eyes", "closed"), ("gazey", None), "closed eyes cannot look anywhere"),
)

BY_NAME: dict[str, Choice | Number | Vector] = {s.name: s for s in SPEC}
NONMANUAL_COLUMNS: tuple[str, ...] = tuple(
    c for s in SPEC for c in (s.columns if isinstance(s, Vector) else (s.name,)))
HIP_COLUMNS: tuple[str, ...] = tuple(c for s in SPEC if isinstance(s, Vector) for c in s.columns)
CHANNELS: tuple[str, ...] = ("emotion", "brows", "eyes", "mouth", "head", "gaze", "hips")


def default_of(number: Number, qualified: str | None) -> float | None:
    if isinstance(number.default, Mapping):
        return number.default.get(qualified or "")
    return number.default


def nonmanual_schema() -> dict[str, object]:
    """The extension as JSON-ready data (what the editor reads)."""
    cols: list[dict[str, object]] = []
    for s in SPEC:
        if isinstance(s, Choice):
            cols.append({"name": s.name, "kind": "choice", "values": list(s.values), "help": s.help})
        elif isinstance(s, Number):
            default = dict(s.default) if isinstance(s.default, Mapping) else s.default
            cols.append({"name": s.name, "kind": "number", "min": s.lo, "max": s.hi, "unit": s.unit,
                         "of": s.of, "default": default, "help": s.help})
        else:
            cols.append({"name": s.name, "kind": "vector", "columns": list(s.columns), "min": s.lo,
                         "max": s.hi, "unit": s.unit, "inflection": s.inflection, "help": s.help})
    return {"version": EXTENSION_VERSION, "columns": cols,
            "conflicts": [[list(a), list(b), why] for a, b, why in CONFLICTS]}


def _choices(s: Choice, cells: np.ndarray, ctx: RowContext, out: list[dict[str, object]]) -> None:
    for i in np.flatnonzero(cells != ""):
        raw = str(cells[i])
        word = raw.strip().lower()
        if word in s.values:
            out[i][s.name] = word
            continue
        near = difflib.get_close_matches(word, s.values, n=1, cutoff=0.6)
        hint = f"did you mean {near[0]}?" if near else f"use one of {', '.join(s.values)}"
        ctx.err(i, s.name, "unknown-value", f"{s.name} {raw!r} is not one of {', '.join(s.values)}", raw,
                hint)


def parse_nonmanuals(col: Mapping[str, np.ndarray], n: int, ctx: RowContext,
                     inflections: bool = True) -> tuple[list[dict[str, object]], bool]:
    """Per row, the filled non-manual cells as values; errors go to `ctx`. (values, decimal commas)."""
    out: list[dict[str, object]] = [{} for _ in range(n)]
    comma = False
    vectors = {s.name: s.axes for s in SPEC if isinstance(s, Vector) and (inflections or not s.inflection)}
    bounds = {c: (s.lo, s.hi, s.unit) for s in SPEC if isinstance(s, Vector) for c in s.columns}
    groups, used = inflection_groups(dict(col), n, ctx, groups=vectors, bounds=lambda c: bounds[c])
    comma |= used
    for name, (vals, ok) in groups.items():
        for i in np.flatnonzero(ok):
            out[i][name] = tuple(float(v) for v in vals[i])
    for s in SPEC:
        if s.name not in col:
            continue
        if isinstance(s, Choice):
            _choices(s, col[s.name], ctx, out)
        elif isinstance(s, Number):
            v, used = numbers(col[s.name], s.name, ctx, s.lo, s.hi, s.unit)
            comma |= used
            good = np.isfinite(v) & (v >= s.lo) & (v <= s.hi)
            for i in np.flatnonzero(good):
                out[i][s.name] = float(v[i])
    _check_rows(col, ctx, out)
    return out, comma


def _check_rows(col: Mapping[str, np.ndarray], ctx: RowContext, out: list[dict[str, object]]) -> None:
    """Qualifiers without what they qualify, and cells that contradict each other."""
    filled = {c: col[c] != "" for c in col if c in BY_NAME}
    for s in SPEC:
        if not isinstance(s, Number) or s.of is None or s.name not in filled:
            continue
        lone = filled[s.name] & ~filled.get(s.of, np.zeros_like(filled[s.name]))
        for i in np.flatnonzero(lone):
            ctx.err(i, s.name, "orphan-value", f"{s.name} qualifies {s.of}, which is empty in this row",
                    str(col[s.name][i]), f"fill {s.of} as well, or empty {s.name}")
    for (a, va), (b, vb), why in CONFLICTS:
        if a not in filled or b not in filled:
            continue
        both = np.flatnonzero(filled[a] & filled[b])
        for i in both:
            if (va is None or out[i].get(a) == va) and (vb is None or out[i].get(b) == vb):
                ctx.err(i, b, "conflict", f"{a} = {col[a][i]!r} and {b} = {col[b][i]!r} contradict each "
                        f"other: {why}", str(col[b][i]), f"empty {a} or {b} in this row")
