"""The few facts of a SignWriting (FSW) transcription the independent checks compare with.

`first_hand(fsw)` finds the first hand symbol of a sign (ISWA 2010 symbols S100-S204): its base
symbol, fill and rotation. The base symbol's group is the handshape class (see
synth.handshapes.sw_group); the fill says where the palm faces as the signer sees the hand: 0 and 3
white (the palm is seen: facing the signer; in the floor plane, facing up), 1 and 4 half (sideways),
2 and 5 black (the back is seen: facing away from the signer, towards the viewer; floor plane: down).
Fills 0-2 are the wall plane, 3-5 the floor plane.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

_SYMBOL = re.compile(r"S([123][0-9a-f]{2})([0-5])([0-9a-f])\d{3}x\d{3}")
PALM_SEEN = {0: "palm", 1: "side", 2: "back", 3: "palm", 4: "side", 5: "back"}


@dataclass(frozen=True)
class HandSymbol:
    base: int  # e.g. 0x14c
    fill: int  # 0..5
    rotation: int  # 0..15 (8..15: the left hand, mirrored)

    @property
    def palm_seen(self) -> str:
        """What the signer sees of the hand: "palm", "side" or "back"."""
        return PALM_SEEN[self.fill]

    @property
    def plane(self) -> str:
        return "wall" if self.fill <= 2 else "floor"


def first_hand(fsw: str) -> HandSymbol | None:
    """The first hand symbol of an FSW sign, or None when it has none."""
    for m in _SYMBOL.finditer(fsw or ""):
        base = int(m.group(1), 16)
        if 0x100 <= base <= 0x204:
            return HandSymbol(base, int(m.group(2)), int(m.group(3), 16))
    return None


def palm_seen(palm: np.ndarray) -> str:
    """What the signer sees of a hand whose palm faces `palm` (torso frame: +x back, +y up, +z left),
    in SignWriting's terms: the palm faces the signer (+x) or up -> "palm"; away (-x) or down ->
    "back"; sideways -> "side". The largest component decides."""
    k = int(np.argmax(np.abs(palm)))
    if k == 2:
        return "side"
    if k == 0:
        return "palm" if palm[0] > 0 else "back"
    return "palm" if palm[1] > 0 else "back"
