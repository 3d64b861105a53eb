"""The MMS format as data: what the web reads instead of keeping copies of the format's facts.

`mms_schema()` collects, from their owners: the columns and aliases (converter/mms/columns.py), the
inflection groups with their identity values and bounds, the timing modes, the limits, the non-manual
extension (converter/mms/nonmanual.py), the camera presets (converter/cameras.py) and the caption
rule's field. scripts/mms_schema.py writes it to web/src/generated/mms-schema.json (committed; a
test keeps it current) and the server answers it at GET /api/schema.
"""

from __future__ import annotations

from ..cameras import CAMERA_LABELS, DEFAULT_CAMERA
from ..limits import MAX_FPS
from . import columns as cols
from .nonmanual import NONMANUAL_COLUMNS, nonmanual_schema

SCHEMA_VERSION = "1.0"


def _group(name: str) -> dict[str, object]:
    params = []
    for suffix in cols.INFLECTION_GROUPS[name]:
        column = name + suffix
        lo, hi, unit = cols.value_bounds(column)
        params.append({"column": column, "axis": suffix, "identity": cols.identity_value(suffix),
                       "min": lo, "max": hi, "unit": unit})
    return {"name": name, "columns": params}


def mms_schema() -> dict[str, object]:
    """The format as JSON-ready data (its shape is documented in docs/architecture.md)."""
    return {
        "version": SCHEMA_VERSION,
        "columns": {
            "gloss": list(cols.GLOSS_COLUMNS),
            "timing": list(cols.TIMING_COLUMNS),
            "inflection": list(cols.INFLECTION_COLUMNS),
            "nonmanual": list(NONMANUAL_COLUMNS),
        },
        "aliases": dict(cols.ALIASES),
        "modes": list(cols.MODES),
        "inflection_groups": [_group(g) for g in cols.INFLECTION_GROUPS],
        "limits": {
            "max_fps": MAX_FPS,
            "max_row_seconds": cols.MAX_ROW_SECONDS,
            "max_timeline_seconds": cols.MAX_TIMELINE_SECONDS,
            "max_transition_seconds": cols.MAX_TRANSITION_SECONDS,
            "duration_percent": [cols.MIN_PERCENT, cols.MAX_PERCENT],
        },
        "cameras": [{"name": n, "label": label} for n, label in CAMERA_LABELS.items()],
        "default_camera": DEFAULT_CAMERA,
        # Each row of an animation (GLB extras.rows) carries `caption`: the text captions show, or
        # null (converter/captions.py), so players and subtitles apply no rule of their own.
        "caption_field": "caption",
        "nonmanual": nonmanual_schema(),
    }
