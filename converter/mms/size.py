"""How big an MMS is, measured cheaply before it is parsed: lines (counted as the reader counts them),
the widest row and the grid the reader builds (rows x widest row). Pathological input (a million
separators on one line, a 10^5-column header) is refused here, before any table is built.

`check_size` raises `LimitExceeded` (the server answers 413); the reader turns the same measurement
into an error diagnostic naming the limit and the line.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

from ..limits import LimitExceeded
from .csvtext import detect_delimiter, normalise

# The format has about 70 columns; a row of 1000 cells is no MMS. The grid bound keeps the reader's
# table (one Python object per cell) in the hundreds of MB even for a 32 MB file.
MAX_CELLS_PER_ROW = 1_000
MAX_CELLS = 5_000_000
# A day of signing at a sign a second is 86 400 rows; every row costs the planner Python work, so the
# reader stops well above that (blank lines count: the measure is taken before parsing).
MAX_ROWS = 200_000


@dataclass(frozen=True)
class Shape:
    lines: int  # physical lines; CRLF, CR and LF each end one (as the reader reads them)
    widest: int  # cells in the widest record
    widest_line: int  # its 1-based line
    cells: int  # lines x widest: the grid the reader allocates

    @property
    def rows(self) -> int:
        """An upper bound of the data rows (every line but the header; blank lines included)."""
        return max(self.lines - 1, 0)


def line_count(data: str | bytes) -> int:
    """Lines as the reader counts them: CRLF, a lone CR and a lone LF each end one line."""
    if isinstance(data, str):
        return data.count("\n") + data.count("\r") - data.count("\r\n") + 1
    return data.count(b"\n") + data.count(b"\r") - data.count(b"\r\n") + 1


def measure(text: str, sep: str, max_cells_per_row: int = MAX_CELLS_PER_ROW, max_cells: int = MAX_CELLS,
            first_line: int = 1) -> Shape:
    """The shape of `text` (already decoded) split on `sep`. `first_line`: the number of the first line
    of `text` in the file (lines the caller skipped above it).

    Separators inside quotes are not cells. Counting separators per line is exact without quotes; with
    quotes it is an upper bound as long as no quoted cell spans lines (every line has an even number
    of `"`), which is enough when the bound is within the limits. Otherwise the csv module counts the
    records (one in memory at a time; it stops at the first wider than `max_cells_per_row`)."""
    text = normalise(text)
    rows = text.split("\n")
    counts = [line.count(sep) for line in rows]
    at = max(range(len(counts)), key=counts.__getitem__)
    bound = Shape(len(rows), counts[at] + 1, at + first_line, len(rows) * (counts[at] + 1))
    if '"' not in text:
        return bound
    if (bound.widest <= max_cells_per_row and bound.cells <= max_cells
            and not any(line.count('"') % 2 for line in rows)):
        return bound
    widest, widest_line = 1, first_line
    reader = csv.reader(io.StringIO(text), delimiter=sep)
    try:
        for record in reader:
            if len(record) > widest:
                widest, widest_line = len(record), reader.line_num + first_line - 1
                if widest > max_cells_per_row:
                    break  # already too wide: the rest cannot make it acceptable
    except csv.Error:
        pass  # the reader reports malformed CSV itself
    return Shape(len(rows), widest, widest_line, len(rows) * widest)


@dataclass(frozen=True)
class SizeProblem:
    name: str  # the limit: "rows", "cells-per-row" or "cells"
    limit: int
    actual: int
    line: int | None
    message: str
    hint: str


def size_problem(shape: Shape, max_rows: int | None = None, max_cells_per_row: int = MAX_CELLS_PER_ROW,
                 max_cells: int = MAX_CELLS) -> SizeProblem | None:
    """The first limit `shape` breaks, or None."""
    if max_rows is not None and shape.rows > max_rows:
        return SizeProblem("rows", max_rows, shape.rows, None,
                           f"the MMS has {shape.rows} lines of rows, more than the {max_rows} allowed",
                           "split it into shorter MMS files")
    if shape.widest > max_cells_per_row:
        return SizeProblem("cells-per-row", max_cells_per_row, shape.widest, shape.widest_line,
                           f"line {shape.widest_line} has {shape.widest} cells, more than the "
                           f"{max_cells_per_row} a row may have", "an MMS has one cell per column (about "
                           "70 columns exist): check the separators of that line")
    if shape.cells > max_cells:
        return SizeProblem("cells", max_cells, shape.cells, None,
                           f"the MMS has {shape.lines} lines of up to {shape.widest} cells "
                           f"({shape.cells} cells), more than the {max_cells} allowed",
                           "split it into shorter MMS files, or drop unused columns")
    return None


def check_size(data: str | bytes, max_rows: int | None = None, max_cells_per_row: int = MAX_CELLS_PER_ROW,
               max_cells: int = MAX_CELLS) -> Shape:
    """Measure an MMS (bytes are decoded as the reader decodes them) and raise `LimitExceeded` naming
    the first limit it breaks: "rows" (lines after the header, blank ones included, so a caller with
    a strict row limit should allow slack or count again after parsing), "cells-per-row", "cells"."""
    from .decode import decode_bytes

    if isinstance(data, (bytes, bytearray, memoryview)):
        if max_rows is not None and line_count(bytes(data)) - 1 > max_rows:  # before decoding
            rows = line_count(bytes(data)) - 1
            raise LimitExceeded("rows", max_rows, rows, f"the MMS has {rows} lines of rows, more than "
                                f"the {max_rows} allowed", "split it into shorter MMS files")
        text, _ = decode_bytes(bytes(data))
        if text is None:  # not text: the reader says why
            return Shape(line_count(bytes(data)), 1, 1, line_count(bytes(data)))
    else:
        text = data
    text = text.lstrip("\ufeff")
    shape = measure(text, detect_delimiter(text), max_cells_per_row, max_cells)
    problem = size_problem(shape, max_rows, max_cells_per_row, max_cells)
    if problem is not None:
        raise LimitExceeded(problem.name, problem.limit, problem.actual, problem.message, problem.hint)
    return shape
