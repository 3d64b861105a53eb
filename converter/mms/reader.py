"""Read an MMS (path, text or bytes) into typed rows plus diagnostics. Never raises on bad input."""

from __future__ import annotations

import csv
import difflib
import io
import os
import re

import numpy as np
import pandas as pd

from ..timeline.plan import INFLECTION_GROUPS
from . import columns as cols
from .decode import load_source
from .diagnostics import Diagnostic, error, warning
from .table import MmsRow, MmsTable, is_hold

MAX_DIAGNOSTICS = 200  # beyond this the user learns nothing new; one summary says how many more
_DELIMITERS = (",", ";", "\t")


class _Collector:
    def __init__(self) -> None:
        self.items: list[Diagnostic] = []
        self.dropped = 0

    def add(self, d: Diagnostic) -> None:
        if len(self.items) < MAX_DIAGNOSTICS or (d.is_error and not any(x.is_error for x in self.items)):
            self.items.append(d)
        else:
            self.dropped += 1

    def result(self) -> tuple[Diagnostic, ...]:
        items = list(self.items)
        if self.dropped:
            items.append(error("too-many-problems", f"{self.dropped} more problems not listed",
                               hint="fix the ones above first")
                         if any(d.is_error for d in items) else
                         warning("too-many-problems", f"{self.dropped} more warnings not listed"))
        return tuple(items)


def read_mms(source: str | bytes | os.PathLike, *, inflections: bool = True) -> MmsTable:
    """Read an MMS. `source`: a path (os.PathLike, or a one-line str naming a file), CSV text, or bytes.

    `inflections=False` skips the inflection columns ("without inflection"): they are neither parsed
    nor validated. Problems come back in `MmsTable.diagnostics`; rows with errors are still listed.
    """
    out = _Collector()
    try:
        text, name, diags = load_source(source)
    except (TypeError, ValueError, OSError) as exc:  # e.g. a path with a NUL byte
        return MmsTable((), (), (error("file", f"cannot read the input ({exc})"),))
    for d in diags:
        out.add(d)
    if text is None:
        return MmsTable((), (), out.result(), source=name)
    try:
        return _read_text(text, name, out, inflections)
    except Exception as exc:  # noqa: BLE001 - last line of defence: a value, never a trace
        out.add(error("unreadable", f"the table could not be read ({exc.__class__.__name__}: {exc})",
                      hint="save it as a CSV with one header row"))
        return MmsTable((), (), out.result(), source=name)


def detect_delimiter(text: str) -> str:
    """The separator of the header line: the most frequent of , ; TAB outside quotes (',' on ties)."""
    for raw in text.splitlines():
        if raw.strip().strip(",;\t"):
            header = raw
            break
    else:
        return ","
    unquoted = "".join(header.split('"')[::2])
    counts = {d: unquoted.count(d) for d in _DELIMITERS}
    best = max(_DELIMITERS, key=lambda d: (counts[d], d == ","))
    return best if counts[best] else ","


def _parse_frame(text: str, sep: str) -> pd.DataFrame:
    opts = dict(sep=sep, header=None, dtype=str, keep_default_na=False, skip_blank_lines=False,
                quotechar='"', engine="c")
    try:
        return pd.read_csv(io.StringIO(text), **opts)
    except pd.errors.ParserError as exc:
        if "Expected" not in str(exc):
            raise
    # Some rows have more cells than the first line: widen to the longest row.
    width = max((len(r) for r in csv.reader(io.StringIO(text), delimiter=sep)), default=1)
    return pd.read_csv(io.StringIO(text), names=list(range(width)), **opts)


def _read_text(text: str, name: str, out: _Collector, inflections: bool) -> MmsTable:
    text = text.lstrip("\ufeff")
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    if not text.strip():
        out.add(error("empty", "the MMS is empty", hint="the first line names the columns "
                      "(at least maingloss), then one line per sign"))
        return MmsTable((), (), out.result(), source=name)
    lead = re.match(r"(?:[ \t]*\n)*", text)
    skipped = lead.group().count("\n") if lead else 0  # blank lines above the header still count
    text = text[lead.end():] if lead else text
    sep = detect_delimiter(text)
    try:
        frame = _parse_frame(text, sep)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, csv.Error, ValueError) as exc:
        out.add(error("csv-syntax", f"not a well-formed CSV table: {exc}",
                      hint="check quotes (\") and separators"))
        return MmsTable((), (), out.result(), delimiter=sep, source=name)
    grid = frame.to_numpy(dtype=object, na_value="")
    if _needs_strip(text, sep):
        for j in range(grid.shape[1]):
            grid[:, j] = [c.strip() for c in grid[:, j].tolist()]
    records = np.flatnonzero((grid != "").any(axis=1))
    if len(records) == 0:
        out.add(error("empty", "the MMS has no header and no rows",
                      hint="the first line names the columns (at least maingloss)"))
        return MmsTable((), (), out.result(), delimiter=sep, source=name)
    header_at = int(records[0])
    data_at = records[1:]
    header = [str(h) for h in grid[header_at]]
    data = grid[data_at]
    header_line = header_at + 1 + skipped
    col_of = _map_header(header, data, out, header_line)
    if "maingloss" not in col_of:
        return MmsTable((), tuple(col_of), out.result(), delimiter=sep, source=name)

    lines = (data_at + 1 + skipped).tolist()  # spreadsheet lines (the header's included)
    n = len(data_at)
    if n == 0:
        out.add(error("no-rows", "the MMS has a header but no rows", line=header_line,
                      hint="add one line per sign under the header"))
    col = {c: data[:, j] for c, j in col_of.items()}
    ctx = _Context(lines, out, header_line)
    _check_extra_cells(header, data, ctx)
    gloss = col["maingloss"]
    for i in np.flatnonzero(gloss == ""):
        ctx.err(i, "maingloss", "empty-gloss", "the row has no maingloss", "",
                "write the gloss to sign, or <HOLD> to keep the previous pose")
    arms = {side: _none_if_empty(col[side]) if side in col else [None] * n for side in ("domarm", "ndomarm")}
    if n:
        if is_hold(gloss[0]):
            ctx.err(0, "maingloss", "hold-first", "<HOLD> cannot be the first row: there is no previous "
                    "pose to hold", gloss[0], "start with a sign (e.g. gest:PAUSENPOSITION)")
        for side in ("domarm", "ndomarm"):
            if is_hold(arms[side][0]):
                ctx.err(0, side, "hold-first", f"<HOLD> in {side} cannot be in the first row: the arm "
                        "has no previous pose", arms[side][0], f"leave {side} empty in the first row")

    comma = False
    timing: dict[str, np.ndarray] = {}
    for c in ("framestart", "frameend", "transition"):
        if c in col:
            timing[c], used = _numbers(col[c], c, ctx, *_TIMING_BOUNDS[c])
            comma |= used
    pct = np.zeros(n, dtype=bool)
    dur = np.full(n, np.nan)
    if "duration" in col:
        dur, pct, used = _durations(col["duration"], ctx)
        comma |= used
    groups: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if inflections:
        groups, used = _inflections(col, n, ctx)
        comma |= used

    rows = _build_rows(n, lines, gloss, arms, timing, dur, pct, col.get("duration"), groups)
    ordered = tuple(sorted(col_of, key=col_of.get))
    return MmsTable(rows, ordered, out.result(), delimiter=sep, decimal_comma=comma, source=name)


class _Context:
    """Row-addressed diagnostics (index i -> row i + 1 and its spreadsheet line)."""

    def __init__(self, lines: list[int], out: _Collector, header_line: int = 1) -> None:
        self.lines = lines
        self.out = out
        self.header_line = header_line

    def err(self, i: int, column: str | None, code: str, message: str, value: str | None, hint: str) -> None:
        self.out.add(error(code, message, row=int(i) + 1, line=self.lines[i], column=column,
                           value=value, hint=hint))

    def warn(self, i: int, column: str | None, code: str, message: str, value: str | None,
             hint: str) -> None:
        self.out.add(warning(code, message, row=int(i) + 1, line=self.lines[i], column=column,
                             value=value, hint=hint))


def _needs_strip(text: str, sep: str) -> bool:
    """Cells need trimming only when white space touches a separator or a line end, or with quotes."""
    if '"' in text or text[:1].isspace() or text.rstrip("\n")[-1:].isspace():
        return True
    spaces = " " if sep == "\t" else " \t"
    return any(w + d in text or d + w in text for w in spaces for d in (sep, "\n"))


def _map_header(header: list[str], data: np.ndarray, out: _Collector, hl: int) -> dict[str, int]:
    """canonical column name -> position; unknown names warned, duplicates are errors."""
    col_of: dict[str, int] = {}
    unknown: list[int] = []
    for j, raw in enumerate(header):
        key = cols.canonical(raw)
        if not key:
            if (data[:, j] != "").any():
                out.add(warning("unnamed-column", f"column {j + 1} has no name; its cells are ignored",
                                line=hl, hint="give the column a name from the MMS column list"))
            continue
        if key in cols.ALL_COLUMNS:
            if key in col_of:
                first = header[col_of[key]]
                out.add(error("duplicate-column", f"column {key} appears twice ({first!r} and {raw!r})",
                              line=hl, column=key, value=raw, hint="keep one of them"))
                continue
            col_of[key] = j
        else:
            unknown.append(j)
    if "maingloss" not in col_of and unknown and unknown[0] == 0:
        # Upstream reads the first column as the gloss whatever its name (one of its own examples
        # is headed `q`): accept that, but say so.
        col_of["maingloss"] = 0
        unknown = unknown[1:]
        out.add(warning("maingloss-guessed", f"no maingloss column: the first column {header[0]!r} is "
                        "read as maingloss", line=hl, column="maingloss", value=header[0],
                        hint=f"rename the first column {header[0]!r} to maingloss"))
    for j in unknown:
        near = difflib.get_close_matches(cols.canonical(header[j]), cols.ALL_COLUMNS, n=1, cutoff=0.75)
        out.add(warning("unknown-column", f"unknown column {header[j]!r} is ignored", line=hl,
                        column=header[j], value=header[j],
                        hint=f"did you mean {near[0]}?" if near else "see docs/mms-format.md"))
    if "maingloss" not in col_of:
        out.add(error("missing-maingloss", "the header has no maingloss column", line=hl,
                      column="maingloss", value=",".join(header)[:200],
                      hint="the first line must name the columns, one of them maingloss"))
    return col_of


def _check_extra_cells(header: list[str], data: np.ndarray, ctx: _Context) -> None:
    for j in range(1, len(header)):
        if header[j]:
            continue
        filled = np.flatnonzero(data[:, j] != "")
        if len(filled) and all(h == "" for h in header[j:]):
            for i in filled[:5]:
                ctx.warn(i, None, "extra-cells", f"the row has more cells than the header (cell {j + 1}); "
                         "they are ignored", data[i, j], "remove the extra cells or name the column")
            return


def _to_float(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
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


def _numbers(s: np.ndarray, column: str, ctx: _Context, lo: float, hi: float,
             unit: str) -> tuple[np.ndarray, bool]:
    v, empty, used = _to_float(s)
    _report_bad(s, v, empty, column, ctx, unit)
    _report_range(s, v, column, ctx, lo, hi, unit)
    return v, used


def _report_bad(s: np.ndarray, v: np.ndarray, empty: np.ndarray, column: str, ctx: _Context,
                unit: str, pct_ok: bool = False) -> None:
    bad = ~empty & ~np.isfinite(v)
    example = "0.5 or 80%" if pct_ok else ("0.5" if unit == "s" else "1.5 (or 1,5)")
    for i in np.flatnonzero(bad):
        ctx.err(i, column, "bad-number", f"{column} must be a finite number ({unit})", s[i],
                f"write a number such as {example}, or leave the cell empty")


def _report_range(s: np.ndarray, v: np.ndarray, column: str, ctx: _Context, lo: float, hi: float,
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
            "factor": "scales are factors (1 = unchanged)"}.get(unit, "")


_TIMING_BOUNDS = {
    "framestart": (0.0, cols.MAX_TIMELINE_SECONDS, "s"),
    "frameend": (0.0, cols.MAX_TIMELINE_SECONDS, "s"),
    "transition": (0.0, cols.MAX_TRANSITION_SECONDS, "s"),
}


def _durations(s: np.ndarray, ctx: _Context) -> tuple[np.ndarray, np.ndarray, bool]:
    """Seconds, or `N%` of the recording (value N/100, pct mask True)."""
    pct = np.array([c.endswith("%") for c in s.tolist()], dtype=bool)
    body = np.array([c.rstrip("%").strip() for c in s.tolist()], dtype=object) if pct.any() else s
    v, empty, used = _to_float(body)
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


def _inflections(col: dict[str, np.ndarray], n: int,
                 ctx: _Context) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], bool]:
    """group -> (values (n, k), complete-and-valid mask (n,)). Partly filled rows are errors."""
    groups: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    used = False
    for group in INFLECTION_GROUPS:
        names = cols.group_columns(group)
        present = [c for c in names if c in col]
        if not present:
            continue
        missing = [c for c in names if c not in col]
        if missing:
            filled_any = any((col[c] != "").any() for c in present)
            msg = f"group {group} needs all of its columns; the header lacks {', '.join(missing)}"
            hint = f"add the columns {', '.join(missing)} (or remove {', '.join(present)})"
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
            lo, hi, unit = cols.value_bounds(c)
            v, empty, u = _to_float(col[c])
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
                    f"fill all {len(names)} {group} columns (identity: 0 for offsets and angles, "
                    "1 for scales) or leave them all empty")
        ok = (count == len(names)) & np.isfinite(vals).all(axis=1)
        groups[group] = (vals, ok)
    return groups, used


def _none_if_empty(s: np.ndarray) -> list[str | None]:
    return [v or None for v in s.tolist()]


def _build_rows(n: int, lines: list[int], gloss: np.ndarray, arms: dict[str, list[str | None]],
                timing: dict[str, np.ndarray], dur: np.ndarray, pct: np.ndarray,
                dur_text: np.ndarray | None, groups: dict[str, tuple[np.ndarray, np.ndarray]]
                ) -> tuple[MmsRow, ...]:
    def column(c: str) -> list[float | None]:
        if c not in timing:
            return [None] * n
        v = timing[c]
        return np.where(np.isfinite(v), v, None).tolist()

    fs, fe, tr = column("framestart"), column("frameend"), column("transition")
    du = np.where(np.isfinite(dur), dur, None).tolist()
    dt = _none_if_empty(dur_text) if dur_text is not None else [None] * n
    pc = pct.tolist()
    infl: list[dict[str, tuple[float, ...]]] = [{} for _ in range(n)]
    for group, (vals, ok) in groups.items():
        for i in np.flatnonzero(ok):
            infl[i][group] = tuple(vals[i].tolist())
    return tuple(
        MmsRow(i + 1, lines[i], g, a, b, fs[i], fe[i], du[i], pc[i], dt[i], tr[i], infl[i])
        for i, (g, a, b) in enumerate(zip(gloss.tolist(), arms["domarm"], arms["ndomarm"], strict=True))
    )
