"""Errors and warnings as values: what went wrong, where (row, line, column), and how to fix it."""

from __future__ import annotations

from dataclasses import dataclass

ERROR = "error"
WARNING = "warning"


@dataclass(frozen=True)
class Diagnostic:
    """One finding about an MMS.

    row: 1-based data row (None for the file or the header); line: the line as a spreadsheet shows
    it (header = 1); column: the canonical column name (None when the whole row or file is meant).
    """

    severity: str  # "error" or "warning"
    code: str  # stable, machine-readable (e.g. "bad-number", "unknown-gloss")
    message: str
    row: int | None = None
    line: int | None = None
    column: str | None = None
    value: str | None = None  # the offending text as written
    hint: str = ""  # how to fix it

    @property
    def is_error(self) -> bool:
        return self.severity == ERROR

    def to_dict(self) -> dict[str, object]:
        return {
            "severity": self.severity,
            "code": self.code,
            "row": self.row,
            "line": self.line,
            "column": self.column,
            "value": self.value,
            "message": self.message,
            "hint": self.hint,
        }

    def where(self) -> str:
        parts = []
        if self.line is not None:
            parts.append(f"line {self.line}")
        if self.row is not None:
            parts.append(f"row {self.row}")
        if self.column is not None:
            parts.append(f"column {self.column}")
        return ", ".join(parts) or "file"

    def __str__(self) -> str:
        value = f" [{self.value!r}]" if self.value is not None else ""
        hint = f" Fix: {self.hint}" if self.hint else ""
        return f"{self.severity}: {self.where()}{value}: {self.message}.{hint}"


def error(code: str, message: str, **where: object) -> Diagnostic:
    return Diagnostic(ERROR, code, message, **where)  # type: ignore[arg-type]


def warning(code: str, message: str, **where: object) -> Diagnostic:
    return Diagnostic(WARNING, code, message, **where)  # type: ignore[arg-type]


def errors_of(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if d.is_error]


def warnings_of(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if not d.is_error]
