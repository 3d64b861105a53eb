"""CSV text -> a grid of cells: the separator, the header and the rows, as the editor splits them too.

One behaviour on both sides: tests/vectors/csv/*.json hold tricky texts with the expected separator,
header and cells, checked against this module (pytest) and web/src/editor/csv.js (node --test).
The rules: lines above the header that hold only separators and white space are blank (spreadsheets
export empty rows as `,,,`); the separator is the most frequent of , ; TAB in the header line outside
quoted cells (',' on ties, ',' when there is none); RFC 4180 quoting; cells trimmed.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

DELIMITERS = (",", ";", "\t")
_BLANK_LINE = re.compile(r"[ \t,;]*\n")  # above the header, a line of only separators is blank


@dataclass(frozen=True)
class Grid:
    delimiter: str
    header: list[str]
    rows: np.ndarray  # (n, width) object array of str: the data records, padded to the widest
    lines: list[int]  # the text line (1-based) of each data row
    header_line: int


def normalise(text: str) -> str:
    """Without a BOM, with \\n line ends."""
    text = text.lstrip("\ufeff")
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


def leading_blank_lines(text: str) -> int:
    """How many lines above the header are blank (empty, white space or separators only)."""
    n, at = 0, 0
    while (m := _BLANK_LINE.match(text, at)) is not None:
        n, at = n + 1, m.end()
    return n


def detect_delimiter(text: str) -> str:
    """The separator of the header line: the most frequent of , ; TAB outside quotes (',' on ties)."""
    header = next((line for line in normalise(text).split("\n") if line.strip(" \t,;")), "")
    unquoted = "".join(header.split('"')[::2])
    counts = {d: unquoted.count(d) for d in DELIMITERS}
    best = max(DELIMITERS, key=lambda d: (counts[d], d == ","))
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


def _needs_strip(text: str, sep: str) -> bool:
    """Cells need trimming only when white space touches a separator or a line end, or with quotes."""
    if '"' in text or text[:1].isspace() or text.rstrip("\n")[-1:].isspace():
        return True
    spaces = " " if sep == "\t" else " \t"
    return any(w + d in text or d + w in text for w in spaces for d in (sep, "\n"))


def split_cells(text: str) -> Grid | None:
    """The grid of a normalised, non-blank text; None when no line has a cell (raises pandas' and
    csv's errors for malformed text)."""
    skipped = leading_blank_lines(text)
    body = text.split("\n", skipped)[-1] if skipped else text
    if not body.strip(" \t,;\n"):
        return None
    sep = detect_delimiter(body)
    grid = _parse_frame(body, sep).to_numpy(dtype=object, na_value="")
    if _needs_strip(body, sep):
        for j in range(grid.shape[1]):
            grid[:, j] = [c.strip() for c in grid[:, j].tolist()]
    records = np.flatnonzero((grid != "").any(axis=1))
    if len(records) == 0:
        return None
    header_at, data_at = int(records[0]), records[1:]
    return Grid(sep, [str(h) for h in grid[header_at]], grid[data_at], (data_at + 1 + skipped).tolist(),
                header_at + 1 + skipped)
