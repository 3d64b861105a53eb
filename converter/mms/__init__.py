"""The MMS format and its reader: a path, text or bytes -> typed rows and diagnostics (see
docs/mms-format.md). Planning lives in converter.timeline; read + plan is converter.pipeline.check."""

from __future__ import annotations

from .diagnostics import Diagnostic
from .reader import read_mms
from .table import MmsRow, MmsTable

__all__ = ["Diagnostic", "MmsRow", "MmsTable", "read_mms"]
