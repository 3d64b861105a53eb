"""The 46 MMS columns, their aliases, the inflection groups with their identity values, the timing
modes, and the sane bounds every numeric value must respect. This module owns these facts; the web
reads them from the generated schema (converter/mms/schema.py)."""

from __future__ import annotations

import math

GLOSS_COLUMNS: tuple[str, ...] = ("maingloss", "domarm", "ndomarm")
TIMING_COLUMNS: tuple[str, ...] = ("framestart", "frameend", "duration", "transition")
# Older files (and the upstream examples) call the arm overrides domgloss / ndomgloss.
ALIASES: dict[str, str] = {"domgloss": "domarm", "ndomgloss": "ndomarm"}
# How framestart/frameend/duration are read: "relative" (durations, one row after the other),
# "absolute" (framestart/frameend place each row), "auto" (absolute when framestart is filled).
MODES: tuple[str, ...] = ("auto", "relative", "absolute")

# Inflection groups and their values, in MMS units (cm, rad, factor), in this order. A group is
# all-or-nothing per row: its columns are filled together or left empty.
INFLECTION_GROUPS: dict[str, tuple[str, ...]] = {
    "torsoreloc": ("x", "y", "z", "ax", "ay", "az"),
    "headrot": ("x", "y", "z"),
    "domshoulderreloc": ("x", "y", "z"),
    "ndomshoulderreloc": ("x", "y", "z"),
    "domhandreloc": ("x", "y", "z", "ax", "ay", "az", "sx", "sy", "sz"),
    "ndomhandreloc": ("x", "y", "z", "ax", "ay", "az", "sx", "sy", "sz"),
    "domhandrot": ("x", "y", "z"),
    "ndomhandrot": ("x", "y", "z"),
}
SCALE_SUFFIXES: tuple[str, ...] = ("sx", "sy", "sz")


def identity_value(suffix: str) -> float:
    """The value that leaves the sign as recorded: 1 for a scale, 0 for offsets and angles."""
    return 1.0 if suffix in SCALE_SUFFIXES else 0.0


def group_identity(group: str) -> tuple[float, ...]:
    return tuple(identity_value(s) for s in INFLECTION_GROUPS[group])


def group_columns(group: str) -> tuple[str, ...]:
    return tuple(group + suffix for suffix in INFLECTION_GROUPS[group])


INFLECTION_COLUMNS: tuple[str, ...] = tuple(c for g in INFLECTION_GROUPS for c in group_columns(g))
ALL_COLUMNS: tuple[str, ...] = GLOSS_COLUMNS + TIMING_COLUMNS + INFLECTION_COLUMNS
assert len(ALL_COLUMNS) == 46

# Hard bounds (inclusive). A value outside is an error: it is a typo or a unit mix-up (mm for cm,
# degrees for radians, hours for seconds), never a sign a human could perform.
MAX_ROW_SECONDS = 60.0  # one row (duration, hold, framestart..frameend span)
MAX_TIMELINE_SECONDS = 24 * 3600.0  # framestart / frameend / the whole plan (a day of signing)
MAX_TRANSITION_SECONDS = 60.0
MIN_PERCENT, MAX_PERCENT = 1.0, 1000.0  # `N%` durations
MAX_ANGLE = 2 * math.pi + 1e-6  # radians, every rotation column
MAX_SCALE = 10.0  # trajectory scales sx/sy/sz: 0 (collapse on the start point) .. 10
OFFSET_LIMITS_CM: dict[str, float] = {  # translations, by group
    "domhandreloc": 100.0,
    "ndomhandreloc": 100.0,
    "torsoreloc": 50.0,
    "domshoulderreloc": 20.0,
    "ndomshoulderreloc": 20.0,
}


def value_bounds(column: str) -> tuple[float, float, str]:
    """(low, high, unit) allowed for an inflection column."""
    for group in INFLECTION_GROUPS:
        if column.startswith(group) and column[len(group):] in INFLECTION_GROUPS[group]:
            suffix = column[len(group):]
            if group.endswith("rot") or suffix in ("ax", "ay", "az"):
                return -MAX_ANGLE, MAX_ANGLE, "rad"
            if suffix in SCALE_SUFFIXES:
                return 0.0, MAX_SCALE, "factor"
            lim = OFFSET_LIMITS_CM[group]
            return -lim, lim, "cm"
    raise KeyError(column)


def canonical(name: str) -> str:
    """Header text -> canonical column name (trimmed, lower case, aliases resolved)."""
    key = name.strip().lstrip("\ufeff").strip().lower()
    return ALIASES.get(key, key)
