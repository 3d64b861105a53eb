"""Realisation warnings: Diagnostic-like dicts naming the row (converter/mms/diagnostics.py shape)."""

from __future__ import annotations


def warning(code: str, row: int | None, message: str, column: str | None = None, value: object = None,
            hint: str = "") -> dict:
    return {
        "severity": "warning",
        "code": code,
        "row": row,
        "line": None if row is None else row + 1,  # header = line 1
        "column": column,
        "value": None if value is None else str(value),
        "message": message,
        "hint": hint,
    }
