"""The MMS reader: a path, text or bytes -> typed rows and diagnostics (see docs/mms-format.md).

`check` (read + plan) and the planner's types are re-exported lazily: the planner imports this
package's modules, so importing it here eagerly would be circular.
"""

from __future__ import annotations

import importlib

from .diagnostics import Diagnostic
from .reader import read_mms
from .table import MmsRow, MmsTable

_LAZY = {"check": ".pipeline", "PlanOptions": "..timeline.planner", "PlanResult": "..timeline.planner",
         "plan_mms": "..timeline.planner"}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Diagnostic", "MmsRow", "MmsTable", "PlanOptions", "PlanResult", "check", "plan_mms", "read_mms"]
