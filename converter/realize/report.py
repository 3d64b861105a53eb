"""Realisation warnings: Diagnostic dicts (converter/mms/diagnostics.py) naming the row."""

from __future__ import annotations

from ..mms import diagnostics


def warning(code: str, row: int | None, message: str, column: str | None = None, value: object = None,
            hint: str = "") -> dict:
    line = None if row is None else row + 1  # header = line 1
    return diagnostics.warning(code, message, row=row, line=line, column=column,
                               value=None if value is None else str(value), hint=hint).to_dict()


def capped(warnings: list[dict]) -> list[dict]:
    """The warnings cut at the reader's cap (converter/mms/collect.py), with its one summary."""
    from ..mms.collect import MAX_DIAGNOSTICS, Collector

    if len(warnings) <= MAX_DIAGNOSTICS:
        return warnings
    out = Collector()
    for w in warnings:
        out.add(diagnostics.Diagnostic(**w))
    return [d.to_dict() for d in out.result()]


def combined(*steps: list[dict]) -> list[dict]:
    """The warnings of several steps (planning, realisation) as one answer under the one cap: a step's
    own `too-many-problems` summary counts as that many left out, so one summary says it all."""
    from ..mms.collect import Collector

    out = Collector()
    for warnings in steps:
        out.absorb(diagnostics.Diagnostic(**w) for w in warnings)
    return [d.to_dict() for d in out.result()]
