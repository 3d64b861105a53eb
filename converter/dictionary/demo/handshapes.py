"""Handshapes of the demo dictionary: per-joint finger angles, readable and side-independent.

A handshape gives, for each long finger, flexion at the knuckle (MCP), middle joint (PIP) and end
joint (DIP) in degrees from a straight finger, plus spread (degrees away from the middle finger in
the palm plane); and for the thumb the direction its metacarpal points in the hand frame
(components along f = wrist to middle knuckle, r = towards the thumb side, n = out of the palm),
where its proximal segment points, how far its tip bends on, and its roll.

Sources: the shapes of the DGS finger alphabet follow the SignWriting transcription of German
Sign Language fingerspelling shipped by the PyPI package `signwriting` 0.1.19
(`signwriting/fingerspelling/data/gsg.json`, symbol named per letter in `source`), read by eye as
reference; the angles are our own estimates. Synthetic: not validated by signers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

FINGERS: tuple[str, ...] = ("Index", "Middle", "Ring", "Little")
SW_REF = "SignWriting, DGS fingerspelling in PyPI signwriting 0.1.19 fingerspelling/data/gsg.json"

Curl = tuple[float, float, float]  # MCP, PIP, DIP flexion in degrees (0 = straight)
CLOSED = (-3.0, 0.0, -3.0, -6.0)  # spread closing the rig's natural splay: fingers together

EXT: Curl = (0.0, 0.0, 0.0)
RELAX: Curl = (18.0, 22.0, 12.0)
FIST: Curl = (88.0, 100.0, 55.0)
HOOK: Curl = (15.0, 95.0, 65.0)  # X: knuckle up, finger hooked
BENT: Curl = (80.0, 8.0, 5.0)  # flat finger bent at the knuckle
CLAW: Curl = (25.0, 100.0, 70.0)  # E: tips curled down onto the thumb
CUP: Curl = (30.0, 35.0, 30.0)  # C
ROUND: Curl = (55.0, 60.0, 35.0)  # O: tips meet the thumb
DRAPE: Curl = (70.0, 45.0, 20.0)  # M, N: fingers draped over the thumb


@dataclass(frozen=True)
class Thumb:
    """Thumb pose: where its metacarpal and its proximal segment point, in hand-frame components."""

    direction: tuple[float, float, float]  # metacarpal (base to first knuckle), (f, r, n) components
    proximal: tuple[float, float, float]  # proximal segment (first knuckle to last joint), (f, r, n)
    ip: float = 0.0  # degrees the tip bends further, in the same plane
    roll: float = 0.0  # degrees about the metacarpal (turns the nail)


THUMB_OUT = Thumb((0.45, 0.85, 0.25), (0.65, 0.75, 0.10))  # L, 5, Y: spread away from the hand
THUMB_SIDE = Thumb((0.70, 0.50, 0.50), (0.95, 0.20, 0.25), ip=5.0)  # A: along the index's side, up
THUMB_UP = Thumb((0.75, 0.55, 0.35), (0.97, 0.25, 0.0))  # number 1: sticks up out of the fist
THUMB_ACROSS = Thumb((0.40, 0.20, 0.90), (0.35, -0.75, 0.55), ip=20.0)  # B, 4: folded over the palm
THUMB_OVER = Thumb((0.35, 0.15, 0.93), (0.45, -0.80, 0.45), ip=25.0)  # S: across the curled fingers
THUMB_OPPOSE = Thumb((0.55, 0.30, 0.78), (0.75, -0.20, 0.60), ip=15.0, roll=30.0)  # O, D, F: tip to tips
THUMB_CUP = Thumb((0.45, 0.50, 0.74), (0.70, 0.20, 0.70), ip=10.0, roll=20.0)  # C: facing the fingertips
THUMB_UNDER = Thumb((0.35, 0.15, 0.93), (0.50, -0.70, 0.50), ip=30.0)  # E: under the curled tips
THUMB_TUCK = Thumb((0.50, -0.10, 0.86), (0.75, -0.50, 0.40), ip=10.0)  # M, N, T: under the fingers
THUMB_MIDDLE = Thumb((0.60, 0.30, 0.75), (0.85, -0.10, 0.50), ip=5.0)  # K, P: tip at the middle finger
THUMB_O = Thumb((0.60, 0.25, 0.76), (0.85, -0.15, 0.50), ip=15.0, roll=30.0)  # O: tip meets the tips
THUMB_RELAX = Thumb((0.50, 0.60, 0.60), (0.70, 0.45, 0.55), ip=10.0)


@dataclass(frozen=True)
class Handshape:
    name: str
    fingers: tuple[Curl, Curl, Curl, Curl]  # Index, Middle, Ring, Little
    thumb: Thumb
    spread: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # away from the middle finger
    source: str = ""
    notes: str = field(default="", compare=False)


def _hs(name, fingers, thumb, spread=(0, 0, 0, 0), source="", notes=""):
    return Handshape(name, tuple(fingers), thumb, tuple(float(s) for s in spread), source, notes)


def _sw(symbol: str) -> str:
    return f"{SW_REF} ({symbol}); angles estimated"


_TABLE = [
    _hs("rest", [RELAX, (20, 25, 12), (22, 28, 14), (25, 30, 15)], THUMB_RELAX, (2, 0, 2, 4),
        "own estimate: relaxed hand"),
    _hs("flat", [EXT] * 4, THUMB_ACROSS, CLOSED, "own estimate: flat hand, fingers together"),
    _hs("index", [EXT, FIST, FIST, FIST], THUMB_OVER, source="own estimate: pointing index"),
    _hs("fist", [FIST] * 4, THUMB_OVER, source="own estimate: closed fist"),
    # -- DGS finger alphabet -----------------------------------------------------------------------
    _hs("A", [FIST] * 4, THUMB_SIDE, source=_sw("fa:A S1f7")),
    _hs("B", [EXT] * 4, THUMB_ACROSS, CLOSED, _sw("fa:B S147")),
    _hs("C", [CUP] * 4, THUMB_CUP, source=_sw("fa:C S16d")),
    _hs("D", [EXT, ROUND, ROUND, ROUND], THUMB_OPPOSE, source=_sw("fa:D S101")),
    _hs("E", [CLAW] * 4, THUMB_UNDER, source=_sw("fa:E S14a")),
    _hs("F", [(45, 60, 40), EXT, EXT, EXT], THUMB_OPPOSE, (0, 0, 8, 14), _sw("fa:F S1ce")),
    _hs("G", [EXT, FIST, FIST, FIST], THUMB_OVER, source=_sw("fa:G S100, index pointing sideways")),
    _hs("H", [EXT, EXT, FIST, FIST], THUMB_OVER, (-3, 3, 0, 0), _sw("fa:H S115, pointing sideways")),
    _hs("I", [FIST, FIST, FIST, EXT], THUMB_OVER, source=_sw("fa:I S192")),
    _hs("K", [EXT, (40, 0, 0), FIST, FIST], THUMB_MIDDLE, (6, -4, 0, 0), _sw("fa:K S140")),
    _hs("L", [EXT, FIST, FIST, FIST], THUMB_OUT, source=_sw("fa:L S1dc")),
    _hs("M", [DRAPE, DRAPE, DRAPE, FIST], THUMB_TUCK, source=_sw("fa:M S18d, palm down")),
    _hs("N", [DRAPE, DRAPE, FIST, FIST], THUMB_TUCK, source=_sw("fa:N S119, palm down")),
    _hs("O", [(45, 50, 30), (45, 55, 30), (48, 58, 32), (50, 60, 35)], THUMB_O, (0, 0, -2, -4),
        _sw("fa:O S176")),
    _hs("Q", [(10, 10, 5), FIST, FIST, FIST], THUMB_OUT, source=_sw("fa:Q S1f0, pointing down")),
    _hs("R", [(4, 0, 0), (16, 0, 0), FIST, FIST], THUMB_OVER, (-10, 10, 0, 0),
        _sw("fa:R S11a, index and middle crossed")),
    _hs("S", [FIST] * 4, THUMB_OVER, source=_sw("fa:S S203")),
    _hs("T", [(60, 70, 40), FIST, FIST, FIST], THUMB_TUCK, source=_sw("fa:T S1f2, index bent on the thumb")),
    _hs("U", [EXT, EXT, FIST, FIST], THUMB_OVER, (-3, 3, 0, 0), _sw("fa:U S115")),
    _hs("V", [EXT, EXT, FIST, FIST], THUMB_OVER, (14, 10, 0, 0), _sw("fa:V S10e")),
    _hs("W", [EXT, EXT, EXT, FIST], THUMB_TUCK, (12, 0, 12, 0), _sw("fa:W S187")),
    _hs("X", [HOOK, FIST, FIST, FIST], THUMB_OVER, source=_sw("fa:X S106")),
    _hs("Y", [FIST, FIST, FIST, EXT], THUMB_OUT, (0, 0, 0, 12), _sw("fa:Y S19a")),
    _hs("SCH", [(30, 25, 10), (30, 25, 10), (30, 25, 10), (30, 25, 10)], THUMB_OUT, (14, 3, 10, 18),
        _sw("fa:SCH S14c, spread, slightly bent")),
    # -- DGS numbers (palm towards the signer; shapes after gsg.json digits) ----------------------------
    _hs("num1", [FIST] * 4, THUMB_UP, source=_sw("1 S1f5, thumb up")),
    _hs("num2", [EXT, FIST, FIST, FIST], THUMB_OUT, source=_sw("2 S1dc, thumb and index")),
    _hs("num3", [EXT, EXT, FIST, FIST], THUMB_OUT, (8, 8, 0, 0), _sw("3 S11e, thumb, index, middle")),
    _hs("num4", [EXT] * 4, THUMB_ACROSS, (10, 3, 6, 12), _sw("4 S144, four fingers, thumb folded")),
    _hs("num5", [EXT] * 4, THUMB_OUT, (14, 3, 10, 18), _sw("5 S14c, all five spread")),
]

HANDSHAPES: dict[str, Handshape] = {h.name: h for h in _TABLE}
# Letters whose handshape is another letter's: P is K pointing down, J is I with a movement, Z is the
# index tracing a Z; the umlauts and SS are the base letter with a movement.
for _alias, _base in {"P": "K", "J": "I", "Z": "index", "num0": "O"}.items():
    HANDSHAPES[_alias] = HANDSHAPES[_base]


def handshape(name: str) -> Handshape:
    try:
        return HANDSHAPES[name]
    except KeyError:
        raise KeyError(f"unknown handshape {name!r}; known: {', '.join(sorted(HANDSHAPES))}") from None
