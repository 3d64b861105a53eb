"""Facial expressions layered over the clip's own face weights.

Each span adds its recipe (converter/nonmanual/recipes.py) times its envelope (and an emotion's
intensity). Layers combine like light through filters, w = 1 - (1 - a)(1 - b): on a neutral face a
layer shows exactly its weights, on a recorded expression it adds without ever passing 1, and no
weight is clipped (clipping would put a kink in the motion).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .recipes import recipe
from .spans import Envelope, Span


def span_weights(span: Span) -> np.ndarray:
    """(52,) the span's face weights when fully on."""
    if span.channel == "emotion":
        name, intensity = span.value
        return recipe("emotion", name) * intensity
    return recipe(span.channel, span.value[0])


def layer_face(face: np.ndarray, spans: Sequence[Span], envelopes: Sequence[Envelope]) -> None:
    """In place: face (T, 52) with the spans' expressions layered on."""
    keep = np.ones_like(face)
    for span, e in zip(spans, envelopes, strict=True):
        keep[e.at] *= 1.0 - e.weight[:, None] * span_weights(span)[None, :]
    face[:] = 1.0 - (1.0 - face) * keep
