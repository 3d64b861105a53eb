"""Collecting diagnostics: capped, and addressed by data row (index i -> row i + 1 and its line)."""

from __future__ import annotations

from collections.abc import Iterable

from .diagnostics import Diagnostic, error, warning

MAX_DIAGNOSTICS = 200  # beyond this the user learns nothing new; one summary says how many more
SUMMARY = "too-many-problems"  # the summary's code; its value is the number left out


class Collector:
    def __init__(self) -> None:
        self.items: list[Diagnostic] = []
        self.dropped = 0
        self.has_error = False

    def wants(self, is_error: bool) -> bool:
        """Would a finding of this severity be kept? (Costly messages, e.g. "did you mean", are only
        composed for findings that will be shown.)"""
        return len(self.items) < MAX_DIAGNOSTICS or (is_error and not self.has_error)

    def add(self, d: Diagnostic) -> None:
        # Past the cap, still keep the first error: a warning flood must not hide why it failed.
        if self.wants(d.is_error):
            self.items.append(d)
            self.has_error |= d.is_error
        else:
            self.dropped += 1

    def drop(self, is_error: bool) -> None:
        """Count a finding that `wants` refused, without building it."""
        self.dropped += 1
        self.has_error |= is_error

    def absorb(self, diagnostics: Iterable[Diagnostic]) -> None:
        """Add another collector's result: its `too-many-problems` summary counts as that many dropped."""
        for d in diagnostics:
            if d.code == SUMMARY and d.value is not None and d.value.isdigit():
                self.dropped += int(d.value)
                self.has_error |= d.is_error
            else:
                self.add(d)

    def result(self) -> tuple[Diagnostic, ...]:
        items = list(self.items)
        if self.dropped:
            count = str(self.dropped)
            items.append(error(SUMMARY, f"{self.dropped} more problems not listed", value=count,
                               hint="fix the ones above first")
                         if self.has_error else
                         warning(SUMMARY, f"{self.dropped} more warnings not listed", value=count))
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
