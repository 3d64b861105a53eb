"""Cell values: numbers (decimal point or comma), durations (`N%`), inflection groups; each checked
against the bounds of converter/mms/columns.py, vectorised over a column."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import pandas as pd

from . import columns as cols
from .collect import RowContext
from .columns import INFLECTION_GROUPS
from .diagnostics import error, warning


def to_float(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Cells -> (values with NaN where empty or bad, empty mask, decimal commas used)."""
    empty = s == ""
    v = pd.to_numeric(s, errors="coerce")
    v = np.array(v, dtype=float)
    used = False
    for i in np.flatnonzero(~empty & np.isnan(v)):  # only the cells pandas could not read
        cell = s[i]
        if "," in cell and "." not in cell:
            try:
                v[i] = float(cell.replace(",", "."))
                used = True
            except ValueError:
                pass
    return v, empty, used


def numbers(s: np.ndarray, column: str, ctx: RowContext, lo: float, hi: float,
             unit: str) -> tuple[np.ndarray, bool]:
    v, empty, used = to_float(s)
    _report_bad(s, v, empty, column, ctx, unit)
    _report_range(s, v, column, ctx, lo, hi, unit)
    return v, used


def _report_bad(s: np.ndarray, v: np.ndarray, empty: np.ndarray, column: str, ctx: RowContext,
                unit: str, pct_ok: bool = False) -> None:
    bad = ~empty & ~np.isfinite(v)
    example = "0.5 or 80%" if pct_ok else ("0.5" if unit == "s" else "1.5 (or 1,5)")
    for i in np.flatnonzero(bad):
        ctx.err(i, column, "bad-number", f"{column} must be a finite number ({unit})", s[i],
                f"write a number such as {example}, or leave the cell empty")


def _report_range(s: np.ndarray, v: np.ndarray, column: str, ctx: RowContext, lo: float, hi: float,
                  unit: str) -> None:
    with np.errstate(invalid="ignore"):
        out = np.isfinite(v) & ((v < lo) | (v > hi))
    for i in np.flatnonzero(out):
        ctx.err(i, column, "out-of-range", f"{column} = {v[i]:g} {unit} is outside {lo:g}..{hi:g} {unit}",
                s[i], _range_hint(unit))


def _range_hint(unit: str) -> str:
    return {"s": "timings are in seconds (not frames or milliseconds)",
            "rad": "angles are in radians (45 degrees = 0.785)",
            "cm": "offsets are in centimetres",
            "factor": "scales are factors (1 = unchanged)",
            "Hz": "rates are in Hz (cycles per second)",
            "fraction": "intensities go from 0 (none) to 1 (full)"}.get(unit, "")


TIMING_BOUNDS = {
    "framestart": (0.0, cols.MAX_TIMELINE_SECONDS, "s"),
    "frameend": (0.0, cols.MAX_TIMELINE_SECONDS, "s"),
    "transition": (0.0, cols.MAX_TRANSITION_SECONDS, "s"),
}


def durations(s: np.ndarray, ctx: RowContext) -> tuple[np.ndarray, np.ndarray, bool]:
    """Seconds, or `N%` of the recording (value N/100, pct mask True)."""
    pct = np.array([c.endswith("%") for c in s.tolist()], dtype=bool)
    body = np.array([c.rstrip("%").strip() for c in s.tolist()], dtype=object) if pct.any() else s
    v, empty, used = to_float(body)
    empty = empty & ~pct  # a lone "%" is bad, not empty
    _report_bad(s, v, empty, "duration", ctx, "s", pct_ok=True)
    with np.errstate(invalid="ignore"):
        bad_pct = pct & np.isfinite(v) & ((v < cols.MIN_PERCENT) | (v > cols.MAX_PERCENT))
        bad_sec = ~pct & np.isfinite(v) & ((v < 0) | (v > cols.MAX_ROW_SECONDS))
    for i in np.flatnonzero(bad_pct):
        ctx.err(i, "duration", "out-of-range", f"duration {s[i]} is outside "
                f"{cols.MIN_PERCENT:g}%..{cols.MAX_PERCENT:g}% of the recording", s[i],
                "100% plays the sign as recorded, 50% twice as fast")
    for i in np.flatnonzero(bad_sec):
        ctx.err(i, "duration", "out-of-range",
                f"duration = {v[i]:g} s is outside 0..{cols.MAX_ROW_SECONDS:g} s", s[i],
                "durations are in seconds (0.5), or a percentage of the recording (80%)")
    v = np.where(pct, v / 100.0, v)
    return v, pct, used


def inflection_groups(col: dict[str, np.ndarray], n: int, ctx: RowContext,
                      groups: Mapping[str, tuple[str, ...]] = INFLECTION_GROUPS,
                      bounds: Callable[[str], tuple[float, float, str]] = cols.value_bounds,
                      ) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], bool]:
    """group -> (values (n, k), complete-and-valid mask (n,)). Partly filled rows are errors.
    `groups` (name -> column suffixes) and `bounds` (column -> low, high, unit): upstream's groups
    by default; the non-manual extension passes its own (converter/mms/nonmanual.py)."""
    found: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    used = False
    for group, suffixes in groups.items():
        names = tuple(group + s for s in suffixes)
        present = [c for c in names if c in col]
        if not present:
            continue
        missing = [c for c in names if c not in col]
        if missing:
            filled_any = any((col[c] != "").any() for c in present)
            msg = f"group {group} lacks {', '.join(missing)}"  # the missing columns named once
            hint = f"add {'it' if len(missing) == 1 else 'them'}, or remove the group's other columns"
            if filled_any:
                ctx.out.add(error("incomplete-group", msg, line=ctx.header_line, column=missing[0],
                                  hint=hint))
            else:
                ctx.out.add(warning("incomplete-group", msg + " (its cells are empty: ignored)",
                                    line=ctx.header_line,
                                    column=missing[0], hint=hint))
            continue
        vals = np.empty((n, len(names)))
        empties = np.empty((n, len(names)), dtype=bool)
        for k, c in enumerate(names):
            lo, hi, unit = bounds(c)
            v, empty, u = to_float(col[c])
            used |= u
            _report_bad(col[c], v, empty, c, ctx, unit)
            _report_range(col[c], v, c, ctx, lo, hi, unit)
            with np.errstate(invalid="ignore"):
                v = np.where((v < lo) | (v > hi), np.nan, v)
            vals[:, k] = v
            empties[:, k] = empty
        count = (~empties).sum(axis=1)
        for i in np.flatnonzero((count > 0) & (count < len(names))):
            gone = [c for c, e in zip(names, empties[i], strict=True) if e]
            ctx.err(i, gone[0], "partial-group", f"group {group} is partly filled: {', '.join(gone)} "
                    f"{'is' if len(gone) == 1 else 'are'} empty", "",
                    "fill them (identity: 0 for offsets and angles, 1 for scales) or empty the group")
        ok = (count == len(names)) & np.isfinite(vals).all(axis=1)
        found[group] = (vals, ok)
    return found, used
