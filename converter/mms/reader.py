"""Read an MMS (path, text or bytes) into typed rows plus diagnostics. Never raises on bad input."""

from __future__ import annotations

import csv
import difflib
import os

import numpy as np
import pandas as pd

from . import columns as cols
from .collect import Collector, RowContext
from .csvtext import detect_delimiter, normalise, split_cells
from .decode import load_source
from .diagnostics import error, warning
from .nonmanual import NONMANUAL_COLUMNS, parse_nonmanuals
from .table import MmsRow, MmsTable, is_hold
from .values import TIMING_BOUNDS, durations, inflection_groups, numbers

KNOWN_COLUMNS = cols.ALL_COLUMNS + NONMANUAL_COLUMNS  # upstream's 46 + this project's extension

def read_mms(source: str | bytes | os.PathLike, *, inflections: bool = True) -> MmsTable:
    """Read an MMS. `source`: a path (os.PathLike, or a one-line str naming a file), CSV text, or bytes.

    `inflections=False` skips the inflection columns ("without inflection"): they are neither parsed
    nor validated. Problems come back in `MmsTable.diagnostics`; rows with errors are still listed.
    """
    out = Collector()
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


def _read_text(text: str, name: str, out: Collector, inflections: bool) -> MmsTable:
    text = normalise(text)
    if not text.strip():
        out.add(error("empty", "the MMS is empty", hint="the first line names the columns "
                      "(at least maingloss), then one line per sign"))
        return MmsTable((), (), out.result(), source=name)
    sep = detect_delimiter(text)
    try:
        grid = split_cells(text)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, csv.Error, ValueError) as exc:
        out.add(error("csv-syntax", f"not a well-formed CSV table: {exc}",
                      hint="check quotes (\") and separators"))
        return MmsTable((), (), out.result(), delimiter=sep, source=name)
    if grid is None:
        out.add(error("empty", "the MMS has no header and no rows",
                      hint="the first line names the columns (at least maingloss)"))
        return MmsTable((), (), out.result(), delimiter=sep, source=name)
    header, data, lines, header_line = grid.header, grid.rows, grid.lines, grid.header_line
    col_of = _map_header(header, data, out, header_line)
    if "maingloss" not in col_of:
        return MmsTable((), tuple(col_of), out.result(), delimiter=sep, source=name)

    n = len(lines)  # lines: the spreadsheet lines (the header's included)
    if n == 0:
        out.add(error("no-rows", "the MMS has a header but no rows", line=header_line,
                      hint="add one line per sign under the header"))
    col = {c: data[:, j] for c, j in col_of.items()}
    ctx = RowContext(lines, out, header_line)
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
            timing[c], used = numbers(col[c], c, ctx, *TIMING_BOUNDS[c])
            comma |= used
    pct = np.zeros(n, dtype=bool)
    dur = np.full(n, np.nan)
    if "duration" in col:
        dur, pct, used = durations(col["duration"], ctx)
        comma |= used
    groups: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if inflections:
        groups, used = inflection_groups(col, n, ctx)
        comma |= used
    nonmanuals, used = parse_nonmanuals(col, n, ctx, inflections)
    comma |= used

    rows = _build_rows(n, lines, gloss, arms, timing, dur, pct, col.get("duration"), groups, nonmanuals)
    ordered = tuple(sorted(col_of, key=col_of.get))
    return MmsTable(rows, ordered, out.result(), delimiter=sep, decimal_comma=comma, source=name)

def _map_header(header: list[str], data: np.ndarray, out: Collector, hl: int) -> dict[str, int]:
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
        if key in KNOWN_COLUMNS:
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
        near = difflib.get_close_matches(cols.canonical(header[j]), KNOWN_COLUMNS, n=1, cutoff=0.75)
        out.add(warning("unknown-column", f"unknown column {header[j]!r} is ignored", line=hl,
                        column=header[j], value=header[j],
                        hint=f"did you mean {near[0]}?" if near else "see docs/mms-format.md"))
    if "maingloss" not in col_of:
        out.add(error("missing-maingloss", "the header has no maingloss column", line=hl,
                      column="maingloss", value=",".join(header)[:200],
                      hint="the first line must name the columns, one of them maingloss"))
    return col_of


def _check_extra_cells(header: list[str], data: np.ndarray, ctx: RowContext) -> None:
    for j in range(1, len(header)):
        if header[j]:
            continue
        filled = np.flatnonzero(data[:, j] != "")
        if len(filled) and all(h == "" for h in header[j:]):
            for i in filled[:5]:
                ctx.warn(i, None, "extra-cells", f"the row has more cells than the header (cell {j + 1}); "
                         "they are ignored", data[i, j], "remove the extra cells or name the column")
            return

def _none_if_empty(s: np.ndarray) -> list[str | None]:
    return [v or None for v in s.tolist()]


def _build_rows(n: int, lines: list[int], gloss: np.ndarray, arms: dict[str, list[str | None]],
                timing: dict[str, np.ndarray], dur: np.ndarray, pct: np.ndarray,
                dur_text: np.ndarray | None, groups: dict[str, tuple[np.ndarray, np.ndarray]],
                nonmanuals: list[dict[str, object]]) -> tuple[MmsRow, ...]:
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
        MmsRow(i + 1, lines[i], g, a, b, fs[i], fe[i], du[i], pc[i], dt[i], tr[i], infl[i], nonmanuals[i])
        for i, (g, a, b) in enumerate(zip(gloss.tolist(), arms["domarm"], arms["ndomarm"], strict=True))
    )
