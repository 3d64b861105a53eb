"""How demo signs are described: key poses in the MMS torso frame, handshapes by name, timing in seconds.

Torso frame (docs/architecture.md): origin at the upper chest joint, +x towards the signer's back,
+y up, +z towards the signer's left; positions in centimetres. Directions are words, combined with
'+' ("up+forward"): forward, back, up, down, left, right, and in / out (towards / away from the
body's midline: left / right for the dominant right hand, right / left for the left hand).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ...gloss import GlossRef
from .handshapes import Handshape

_WORDS: dict[str, tuple[float, float, float]] = {
    "forward": (-1.0, 0.0, 0.0),
    "back": (1.0, 0.0, 0.0),
    "up": (0.0, 1.0, 0.0),
    "down": (0.0, -1.0, 0.0),
    "left": (0.0, 0.0, 1.0),
    "right": (0.0, 0.0, -1.0),
}

Vec = tuple[float, float, float]


def direction(words: str | Sequence[float], side: str) -> np.ndarray:
    """Unit torso-frame vector of a direction given in words ('up+forward') or as numbers."""
    if not isinstance(words, str):
        v = np.asarray(words, dtype=float)
    else:
        v = np.zeros(3)
        for raw in words.split("+"):
            w = raw.strip()
            if w in ("in", "out"):
                towards_left = (w == "in") == (side == "right")
                w = "left" if towards_left else "right"
            if w not in _WORDS:
                raise ValueError(f"unknown direction word {raw!r} in {words!r}")
            v = v + np.array(_WORDS[w])
    n = np.linalg.norm(v)
    if n < 1e-9:
        raise ValueError(f"direction {words!r} has no length")
    return v / n


@dataclass(frozen=True)
class Hand:
    """One hand at a key: wrist position (cm, torso frame), where fingers point, where the palm faces."""

    pos: Vec
    fingers: str | Vec
    palm: str | Vec
    shape: str | Handshape  # a name in handshapes.HANDSHAPES, or the angles themselves
    via: tuple[Vec, ...] = ()  # points the wrist passes through on its way to this key

    def moved(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, **changes) -> Hand:
        x, y, z = self.pos
        return replace(self, pos=(x + dx, y + dy, z + dz), **changes)

    def mirrored(self) -> Hand:
        """The same hand on the other side of the body (z negated, left and right swapped)."""
        def flip(d):
            if isinstance(d, str):
                swap = {"left": "right", "right": "left"}
                return "+".join(swap.get(w.strip(), w.strip()) for w in d.split("+"))
            return (d[0], d[1], -d[2])
        return replace(
            self, pos=flip(self.pos), fingers=flip(self.fingers), palm=flip(self.palm),
            via=tuple(flip(v) for v in self.via),
        )


@dataclass(frozen=True)
class Key:
    """A key pose at time `t` (seconds). A hand, the face or the head left out keeps its previous value.

    `hold` repeats the key `hold` seconds later (the pose is held); `head` is (turn to the left, pitch
    down, tilt to the left) in degrees; `face` maps ARKit names to weights.
    """

    t: float
    dom: Hand | None = None
    ndom: Hand | None = None
    face: Mapping[str, float] | None = None
    head: Vec | None = None
    hold: float = 0.0


@dataclass(frozen=True)
class Sign:
    gloss: GlossRef
    duration: float  # seconds; the clip goes rest -> keys -> rest
    keys: tuple[Key, ...]
    description: str
    source: str = "synthetic, authored for the demo dictionary"
    extra: Mapping[str, object] = field(default_factory=dict)
