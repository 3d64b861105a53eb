"""One call: read an MMS and plan it."""

from __future__ import annotations

import os

from ..gloss import Lexicon
from ..timeline.planner import PlanOptions, PlanResult, plan_mms
from .reader import read_mms


def check(source: str | bytes | os.PathLike, lexicon: Lexicon | None = None,
          options: PlanOptions | None = None) -> PlanResult:
    """Read + plan. Errors and warnings come back in the result, never as exceptions."""
    options = options or PlanOptions()
    table = read_mms(source, inflections=not options.without_inflection)
    return plan_mms(table, lexicon, options)
