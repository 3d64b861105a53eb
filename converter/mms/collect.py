"""Collecting diagnostics: capped, and addressed by data row (index i -> row i + 1 and its line)."""

from __future__ import annotations

from .diagnostics import Diagnostic, error, warning

MAX_DIAGNOSTICS = 200  # beyond this the user learns nothing new; one summary says how many more


class Collector:
    def __init__(self) -> None:
        self.items: list[Diagnostic] = []
        self.dropped = 0
        self.has_error = False

    def add(self, d: Diagnostic) -> None:
        # Past the cap, still keep the first error: a warning flood must not hide why it failed.
        if len(self.items) < MAX_DIAGNOSTICS or (d.is_error and not self.has_error):
            self.items.append(d)
            self.has_error |= d.is_error
        else:
            self.dropped += 1

    def result(self) -> tuple[Diagnostic, ...]:
        items = list(self.items)
        if self.dropped:
            items.append(error("too-many-problems", f"{self.dropped} more problems not listed",
                               hint="fix the ones above first")
                         if self.has_error else
                         warning("too-many-problems", f"{self.dropped} more warnings not listed"))
        return tuple(items)


class RowContext:
    """Row-addressed diagnostics (index i -> row i + 1 and its spreadsheet line)."""

    def __init__(self, lines: list[int], out: Collector, header_line: int = 1) -> None:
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
