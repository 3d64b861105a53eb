"""Pass: animation outputs as normalized integers (core glTF 2.0 sampler outputs, no extension needed).

Rotations become normalized shorts (a step of 1/32767, under 0.004 degrees) and morph weights
normalized bytes (steps of 1/255, clamped to [0, 1]); each value is rounded to the nearest step from
the precision it was computed in. Only float outputs added in memory are changed.
"""

from __future__ import annotations

import numpy as np

from ..document import Document
from ..spec import FLOAT, SHORT, UNSIGNED_BYTE
from .channels import channels


def _quantise(animation: dict, path: str, lo: float, steps: int, dtype: type, ctype: int) -> None:
    for ch in channels(animation):
        out = ch.output
        if ch.path != path or not ch.added() or out.component_type != FLOAT:
            continue
        out.array = np.round(np.clip(out.array, lo, 1.0) * steps).astype(dtype)
        out.component_type, out.normalized = ctype, True


def quantise_rotations(doc: Document, animation: dict) -> None:
    """Rotation outputs of `animation` as normalized int16 (x, y, z, w)."""
    _quantise(animation, "rotation", -1.0, 32767, np.int16, SHORT)


def quantise_weights(doc: Document, animation: dict) -> None:
    """Morph-weight outputs of `animation` as normalized uint8."""
    _quantise(animation, "weights", 0.0, 255, np.uint8, UNSIGNED_BYTE)
