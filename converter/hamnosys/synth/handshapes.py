"""HamNoSys handshapes -> the project's handshape angles (converter/dictionary/demo/handshapes.py).

A HamNoSys handshape is a base form (12), a thumb modifier, a bending of the selected fingers, and
per-finger specifications; the result is a demo `Handshape` (per-finger flexion, spread, thumb pose),
built from that table's named curls and thumb poses so both dictionaries share one hand model.

`handshape_class(shape)` sorts a synthesised handshape into the SignWriting hand symbol groups (ISWA
2010: index, index-middle, index-middle-thumb, four fingers, five fingers, little finger, ring finger,
middle finger, index-thumb, thumb/fist) by which fingers it extends: the class the independent check
compares with the SignWriting transcription of the same sign.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...dictionary.demo import handshapes as hs
from ..model import Handshape as Notation

Curl = tuple[float, float, float]

STRAIGHT: Curl = hs.EXT
BENDS: dict[str, Curl] = {
    "straight": hs.EXT,
    "bent": hs.BENT,
    "hooked": hs.HOOK,
    "doublebent": (60.0, 60.0, 25.0),
    "doublehooked": hs.CLAW,
}
PINCH: Curl = (45.0, 60.0, 40.0)  # a finger tip meeting the thumb tip (F, O)
PINCH_FLAT: Curl = (60.0, 8.0, 5.0)  # straight fingers meeting the thumb (flat O, "straight" pinch)
CEE: Curl = hs.CUP
CEE_OPEN: Curl = (18.0, 22.0, 15.0)
SPREAD5 = (14.0, 3.0, 10.0, 18.0)
SPREAD_V = (14.0, 10.0, 0.0, 0.0)
TOGETHER_2 = (-3.0, 3.0, 0.0, 0.0)
THUMB_FLAT_SIDE = hs.Thumb((0.70, 0.55, 0.45), (0.95, 0.30, 0.10), ip=5.0)  # flat hand: along the index
# A hooked index without a thumb modifier: the thumb keeps its unmarked place along the hand, and the
# index curls onto it, its pad against the side of the index's middle joint (the key grip; SignWriting
# writes these signs, e.g. SCHLÜSSEL, with the symbol "fist, index curved, thumb under", S1EA).
THUMB_UNDER_HOOK = hs.Thumb((0.95, 0.10, 0.30), (0.98, 0.17, 0.10), ip=20.0)

# base -> (selected fingers (0 index .. 3 little), curl of the selected, curl of the others, thumb, spread)
_BASES: dict[str, tuple[tuple[int, ...], Curl, Curl, hs.Thumb, tuple[float, float, float, float]]] = {
    "fist": ((), hs.FIST, hs.FIST, hs.THUMB_OVER, (0, 0, 0, 0)),
    "flathand": ((0, 1, 2, 3), STRAIGHT, STRAIGHT, THUMB_FLAT_SIDE, hs.CLOSED),
    "finger2": ((0,), STRAIGHT, hs.FIST, hs.THUMB_OVER, (0, 0, 0, 0)),
    "finger23": ((0, 1), STRAIGHT, hs.FIST, hs.THUMB_OVER, TOGETHER_2),
    "finger23spread": ((0, 1), STRAIGHT, hs.FIST, hs.THUMB_OVER, SPREAD_V),
    "finger2345": ((0, 1, 2, 3), STRAIGHT, STRAIGHT, hs.THUMB_ACROSS, SPREAD5),
    "pinch12": ((0,), PINCH, hs.FIST, hs.THUMB_OPPOSE, (0, 0, 0, 0)),
    "pinchall": ((0, 1, 2, 3), PINCH, PINCH, hs.THUMB_O, (0, 0, -2, -4)),
    "pinch12open": ((0,), PINCH, STRAIGHT, hs.THUMB_OPPOSE, (0, 0, 8, 14)),
    "cee12": ((0,), CEE, hs.FIST, hs.THUMB_CUP, (0, 0, 0, 0)),
    "ceeall": ((0, 1, 2, 3), CEE, CEE, hs.THUMB_CUP, (0, 0, 0, 0)),
    "ceeopen": ((0, 1, 2, 3), CEE_OPEN, CEE_OPEN, hs.THUMB_OUT, SPREAD5),
}
_THUMBS = {"out": hs.THUMB_OUT, "across": hs.THUMB_ACROSS, "open": hs.THUMB_OUT}
_FIST_THUMBS = {"out": hs.THUMB_UP, "across": hs.THUMB_OVER, "open": hs.THUMB_OUT}
_ROUND_BASES = ("pinch12", "pinchall", "pinch12open", "cee12", "ceeall", "ceeopen")


class UnsupportedHandshapeError(ValueError):
    """A handshape detail the synthesiser cannot make (the message says which)."""


def _mix(a: hs.Handshape, b: hs.Handshape, w: float = 0.5) -> hs.Handshape:
    def lerp(x, y):
        return tuple(float(v) for v in (1 - w) * np.asarray(x, float) + w * np.asarray(y, float))

    thumb = hs.Thumb(
        lerp(a.thumb.direction, b.thumb.direction),
        lerp(a.thumb.proximal, b.thumb.proximal),
        (1 - w) * a.thumb.ip + w * b.thumb.ip,
        (1 - w) * a.thumb.roll + w * b.thumb.roll,
    )
    fingers = tuple(lerp(x, y) for x, y in zip(a.fingers, b.fingers, strict=True))
    return hs.Handshape(f"{a.name}~{b.name}", fingers, thumb, lerp(a.spread, b.spread), a.source)


def synth_handshape(n: Notation) -> hs.Handshape:
    """The angles of a HamNoSys handshape; UnsupportedHandshapeError for what cannot be made."""
    if n.base not in _BASES:
        raise UnsupportedHandshapeError(f"unknown base handshape {n.base!r}")
    selected, sel_curl, other_curl, thumb, spread = _BASES[n.base]
    curls = [sel_curl if k in selected else other_curl for k in range(4)]
    if n.bend is not None:
        bend = BENDS[n.bend]
        if n.base in _ROUND_BASES and n.bend == "straight":
            bend = PINCH_FLAT if n.base.startswith("pinch") else (35.0, 0.0, 0.0)
        targets = selected or (0, 1, 2, 3)
        for k in targets:
            curls[k] = bend
    if n.thumb is not None:
        thumb = (_FIST_THUMBS if n.base == "fist" else _THUMBS)[n.thumb]
    elif n.base == "finger2" and n.bend == "hooked":
        thumb = THUMB_UNDER_HOOK
        if n.base in _ROUND_BASES and n.thumb == "open":
            thumb = hs.THUMB_CUP
            curls = [CEE_OPEN if c in (PINCH, CEE) else c for c in curls]
    ip = thumb.ip
    for spec in n.fingers:
        long = [f - 2 for f in spec.fingers if f >= 2]
        if spec.bend is None:
            if n.base in _ROUND_BASES:  # the fingers that form the pinch / cee
                for k in range(4):
                    curls[k] = sel_curl if k in long else (hs.FIST if n.base.endswith("12") else curls[k])
            elif n.base in ("finger2", "finger23", "finger23spread", "fist"):
                for k in long:
                    curls[k] = STRAIGHT  # further extended fingers ("finger2 pinky": index and little)
                if 1 in spec.fingers:
                    thumb = hs.THUMB_OUT
            else:
                raise UnsupportedHandshapeError(
                    f"fingers {spec.fingers} named after {n.base} without a bending"
                )
        else:
            for k in long:
                curls[k] = BENDS[spec.bend]
            if 1 in spec.fingers:
                ip = {"straight": 0.0, "bent": 45.0, "hooked": 70.0}.get(spec.bend, 45.0)
    thumb = replace(thumb, ip=ip) if ip != thumb.ip else thumb
    shape = hs.Handshape(
        f"ham:{n.describe()}",
        tuple(tuple(float(v) for v in c) for c in curls),
        thumb,
        tuple(float(s) for s in spread),
        "HamNoSys " + n.describe(),
    )
    if n.between is not None:
        shape = _mix(shape, synth_handshape(n.between))
    return shape


# -- SignWriting symbol groups ---------------------------------------------------------------------------
SW_GROUPS: tuple[tuple[int, str], ...] = (  # first symbol of each ISWA 2010 hand group
    (0x100, "index"),
    (0x10E, "index-middle"),
    (0x11E, "index-middle-thumb"),
    (0x144, "four-fingers"),
    (0x14C, "five-fingers"),
    (0x186, "little-finger"),
    (0x1A4, "ring-finger"),
    (0x1BA, "middle-finger"),
    (0x1CD, "index-thumb"),
    (0x1F5, "thumb-fist"),
)


def sw_group(base: int) -> str | None:
    """The hand group of a SignWriting base symbol number (0x100..0x204), else None."""
    if not 0x100 <= base <= 0x204:
        return None
    name = None
    for start, n in SW_GROUPS:
        if base >= start:
            name = n
    return name


def handshape_class(shape: hs.Handshape) -> str:
    """The SignWriting hand group of a synthesised handshape, from its finger angles."""
    total = np.array([sum(c) for c in shape.fingers])
    active = [k for k in range(4) if total[k] < 200.0]  # extended, bent or curved: not closed
    curved = [k for k in active if total[k] >= 70.0]
    t = shape.thumb
    thumb_out = t.direction[1] >= 0.6 or t.proximal[1] >= 0.6  # spread away from the hand (r component)
    folded = t.direction[2] >= 0.8  # across the palm or over the curled fingers
    opposed = t.proximal[2] >= 0.45 and t.proximal[1] <= 0.3 and t.roll > 0  # facing the fingertips
    if not active:
        return "thumb-fist"
    if len(active) == 4:
        if 0 in curved and opposed and all(k not in curved for k in (1, 2, 3)):
            return "index-thumb"  # F: index meets the thumb, the others extended
        return "four-fingers" if folded and not curved else "five-fingers"
    s = set(active)
    if s == {0}:
        return "index-thumb" if (thumb_out or opposed) else "index"
    if s == {0, 1}:
        return "index-middle-thumb" if thumb_out else "index-middle"
    if 3 in s or s == {0, 1, 2}:
        return "little-finger"
    if 2 in s:
        return "ring-finger"
    if 1 in s:
        return "middle-finger"
    return "index"
