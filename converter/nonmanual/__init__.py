"""Non-manual signals (this project's MMS extension): face, head, gaze and hips, layered on the
realised body. Columns: converter/mms/nonmanual.py; docs: docs/realization.md, docs/mms-format.md."""

from .layer import layer_nonmanuals
from .spans import RAMP, Span, build_spans

__all__ = ["RAMP", "Span", "build_spans", "layer_nonmanuals"]
