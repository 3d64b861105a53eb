"""Facial recipes: each emotion and marker as FACS action units, each unit as ARKit blendshapes.

Action units (Ekman, Friesen & Hager, FACS 2002) are mapped onto the ARKit shapes that move the
same muscles (Apple's ARFaceAnchor.BlendShapeLocation descriptions); a recipe gives each unit an
intensity 0..1 (FACS A..E is about 0.2..1). Emotions follow the EMFACS prototypes of the six basic
emotions; the grammatical markers are the ones sign-language linguistics describes for yes/no
questions (AU1+2), wh-questions and negation (AU4), wide or squinted eyes (AU5, AU6+7) and mouth
gestures. To add an expression: add its name to converter/mms/nonmanual.py and its units here
(a test requires the two lists to agree).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..face import ARKIT_BLENDSHAPES, FACE_INDEX


def _both(shape: str, w: float = 1.0) -> dict[str, float]:
    return {shape + "Left": w, shape + "Right": w}


# FACS action unit -> ARKit weights at the unit's apex.
ACTION_UNITS: dict[int, dict[str, float]] = {
    1: {"browInnerUp": 1.0},  # inner brow raiser
    2: _both("browOuterUp"),  # outer brow raiser
    4: _both("browDown"),  # brow lowerer
    5: _both("eyeWide"),  # upper lid raiser
    6: _both("cheekSquint"),  # cheek raiser
    7: _both("eyeSquint"),  # lid tightener
    9: _both("noseSneer"),  # nose wrinkler
    10: _both("mouthUpperUp"),  # upper lip raiser
    12: _both("mouthSmile"),  # lip corner puller
    15: _both("mouthFrown"),  # lip corner depressor
    16: _both("mouthLowerDown"),  # lower lip depressor
    17: {"mouthShrugLower": 1.0},  # chin raiser
    18: {"mouthPucker": 1.0},  # lip pucker
    19: {"tongueOut": 1.0},  # tongue show
    20: _both("mouthStretch"),  # lip stretcher
    22: {"mouthFunnel": 1.0},  # lip funneler
    23: {**_both("mouthPress", 0.6), "mouthRollLower": 0.2, "mouthRollUpper": 0.2},  # lip tightener
    24: _both("mouthPress"),  # lip pressor
    25: {**_both("mouthLowerDown", 0.3), **_both("mouthUpperUp", 0.15)},  # lips part
    26: {"jawOpen": 1.0},  # jaw drop
    34: {"cheekPuff": 1.0},  # cheek puff
    43: _both("eyeBlink"),  # eyes closed
}

# name -> {action unit: intensity}
EMOTION_UNITS: dict[str, dict[int, float]] = {
    "neutral": {},
    "happy": {6: 0.7, 12: 1.0, 25: 0.4},
    "sad": {1: 0.9, 4: 0.5, 15: 0.9, 17: 0.4},
    "angry": {4: 1.0, 5: 0.3, 7: 0.7, 23: 0.8, 9: 0.2},
    "surprised": {1: 1.0, 2: 1.0, 5: 0.8, 26: 0.45, 25: 0.5},
    "fearful": {1: 1.0, 2: 0.6, 4: 0.5, 5: 1.0, 20: 0.8, 25: 0.5, 26: 0.15},
    "disgusted": {9: 1.0, 10: 0.7, 15: 0.5, 17: 0.4},
}
MARKER_UNITS: dict[str, dict[str, dict[int, float]]] = {
    "brows": {"raise": {1: 1.0, 2: 1.0}, "furrow": {4: 1.0}},
    "eyes": {"wide": {5: 1.0}, "squint": {6: 0.5, 7: 1.0}, "closed": {43: 1.0}},
    "mouth": {
        "open": {25: 1.0, 26: 0.45},
        "puff": {34: 1.0, 24: 0.4},
        "pursed": {18: 1.0},
        "funnel": {22: 1.0, 25: 0.3},
        "pressed": {24: 1.0, 17: 0.5},  # "mm"
        "tongue": {19: 1.0, 26: 0.2},  # "th"
    },
}


def weights(units: Mapping[int, float]) -> np.ndarray:
    """(52,) ARKit weights of action units at the given intensities (each shape capped at 1)."""
    out = np.zeros(len(ARKIT_BLENDSHAPES))
    for au, level in units.items():
        for shape, w in ACTION_UNITS[au].items():
            out[FACE_INDEX[shape]] += level * w
    return np.minimum(out, 1.0)


def recipe(channel: str, value: str) -> np.ndarray:
    """(52,) weights of an emotion (at intensity 1) or a marker."""
    if channel == "emotion":
        return weights(EMOTION_UNITS[value])
    return weights(MARKER_UNITS[channel][value])


def units_of(channel: str, value: str) -> dict[int, float]:
    return dict(EMOTION_UNITS[value] if channel == "emotion" else MARKER_UNITS[channel][value])
