"""Typed MMS rows: what the reader produces and the planner consumes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

from ..gloss import HOLD, GlossRef
from .diagnostics import Diagnostic, errors_of, warnings_of


def is_hold(text: str | None) -> bool:
    return text is not None and text.strip().upper() == HOLD


@dataclass(frozen=True)
class MmsRow:
    """One data row. Empty cells are None; durations in seconds or as a fraction of the recording."""

    row: int  # 1-based data row
    line: int  # the line as a spreadsheet shows it (header = 1)
    maingloss: str  # as written (trimmed)
    domarm: str | None = None
    ndomarm: str | None = None
    framestart: float | None = None  # seconds
    frameend: float | None = None  # seconds
    duration: float | None = None  # seconds, or a fraction of the nominal length when duration_pct
    duration_pct: bool = False  # the cell was `N%`: duration = N / 100
    duration_text: str | None = None  # as written
    transition: float | None = None  # seconds
    inflections: Mapping[str, tuple[float, ...]] = field(default_factory=dict)  # filled groups only
    nonmanuals: Mapping[str, object] = field(default_factory=dict)  # converter/mms/nonmanual.py; filled only

    @cached_property  # asked for often by the planner; a frozen dataclass still has a __dict__
    def hold(self) -> bool:
        return is_hold(self.maingloss)

    @property
    def gloss(self) -> GlossRef | None:
        return None if self.hold else GlossRef.parse(self.maingloss)


@dataclass(frozen=True)
class MmsTable:
    rows: tuple[MmsRow, ...]
    columns: tuple[str, ...]  # canonical names of the recognised columns, in file order
    diagnostics: tuple[Diagnostic, ...] = ()
    delimiter: str = ","
    decimal_comma: bool = False  # numbers were written `0,5` (German spreadsheet exports)
    source: str = "<text>"

    @property
    def errors(self) -> list[Diagnostic]:
        return errors_of(list(self.diagnostics))

    @property
    def warnings(self) -> list[Diagnostic]:
        return warnings_of(list(self.diagnostics))

    @property
    def ok(self) -> bool:
        return not self.errors

    def __len__(self) -> int:
        return len(self.rows)
