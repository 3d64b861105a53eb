"""What planning takes and gives: options, the result, and its `check --json` shape."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..gloss import GlossRef
from ..mms.columns import INFLECTION_GROUPS
from ..mms.diagnostics import Diagnostic
from .plan import Plan, PlannedRow

DEFAULT_TRANSITION = 0.2  # seconds, for an empty `transition` cell
PART_FILL = 0.7  # a compound part plays 70 % of its slot; the other 30 % is the transition to the next
MAX_SPEED = 3.0  # warn when a row plays its recording faster than this


@dataclass(frozen=True)
class PlanOptions:
    mode: str = "auto"  # "auto" | "relative" | "absolute"
    ignore_gloss_duration: bool = False  # every sign at its recorded length (as 100%)
    without_inflection: bool = False  # drop every inflection
    fps: float = 60.0  # the grid tolerances are expressed in (one frame)
    max_speed: float = MAX_SPEED
    unknown: str = "error"  # unknown glosses: "error", or "fingerspell" (spelled with fa:/num:, warned)


@dataclass(frozen=True)
class PlanResult:
    plan: Plan | None
    errors: list[Diagnostic] = field(default_factory=list)
    warnings: list[Diagnostic] = field(default_factory=list)
    mode: str | None = None

    @property
    def ok(self) -> bool:
        return self.plan is not None and not self.errors

    def to_dict(self) -> dict[str, object]:
        """The `check --json` / `/api/check` shape (compound parts follow their row, with part_of)."""
        rows = plan_rows_dict(self.plan) if self.plan is not None else []
        return {
            "rows": rows,
            "duration": self.plan.duration if self.plan is not None else None,
            "mode": self.mode,
            "errors": [d.to_dict() for d in self.errors],
            "warnings": [d.to_dict() for d in self.warnings],
        }


def _num(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else round(float(x), 6)


def _entry(p: PlannedRow, gloss: str, cls: str | None, start: float, end: float, speed: float,
           part_of: int | None) -> dict[str, object]:
    return {
        "row": p.row, "line": p.line, "gloss": gloss, "class": cls, "start": _num(start), "end": _num(end),
        "speed": _num(speed), "hold": p.hold,
        "inflections": [g for g in INFLECTION_GROUPS if g in p.inflections], "part_of": part_of,
        "arms": [{"side": a.side, "gloss": a.text, "hold": a.hold} for a in p.arms],
        "nonmanuals": dict(p.nonmanuals),
    }


def plan_rows_dict(plan: Plan) -> list[dict[str, object]]:
    out: list[dict[str, object]] = []
    for p in plan.rows:
        if p.part is None:
            cls = None if p.hold or p.gloss is None else p.gloss.cls
            out.append(_entry(p, p.text, cls, p.start, p.end, p.speed, None))
            continue
        if p.part == 0:
            whole = GlossRef.parse(p.text)
            s, e = p.span or (p.start, p.end)
            parts = [q for q in plan.rows if q.row == p.row and q.part is not None]
            played = sum(q.duration for q in parts)
            rec = sum(q.nominal or 0.0 for q in parts)
            speed = rec / played if played > 0 and rec > 0 else float("nan")
            out.append(_entry(p, p.text, whole.cls, s, e, speed, None))
        out.append(_entry(p, str(p.gloss), p.gloss.cls if p.gloss else None, p.start, p.end, p.speed, p.row))
    return out
