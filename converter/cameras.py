"""The camera presets the player offers (names and labels); the video export accepts the same names.

The framing of each preset is the player's (web/src/player/cameras.js); which presets exist is here,
published to the web through the MMS schema (converter/mms/schema.py).
"""

from __future__ import annotations

CAMERA_LABELS: dict[str, str] = {
    "front": "Front",
    "three-quarter": "Three-quarter",
    "side": "Side",
    "hands": "Hands",
}
CAMERAS: tuple[str, ...] = tuple(CAMERA_LABELS)
DEFAULT_CAMERA = "front"
