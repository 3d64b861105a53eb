"""The demo dictionary's signs, as data: every gloss the upstream example MMS files name.

Synthetic, authored for this project, not validated by signers. Positions are wrist positions in
centimetres in the MMS torso frame (+x back, +y up, +z the signer's left; origin at the upper chest
joint, about 23 cm below the shoulders). The right hand is the dominant one.
"""

from __future__ import annotations

from ...gloss import GlossRef
from .handshapes import HANDSHAPES
from .spec import Hand, Key, Sign

# Where things happen (cm, torso frame).
SPELL = (-27.0, 9.0, -14.0)  # fingerspelling: in front of the right shoulder, a little low
COUNT = (-26.0, 7.0, -12.0)  # numbers: the same place, palm towards the signer
NEUTRAL = (-30.0, 3.0, -10.0)  # neutral signing space in front of the chest

LETTER_SOURCE = "synthetic; handshape after SignWriting DGS fingerspelling (signwriting 0.1.19, gsg.json)"
NUMBER_SOURCE = "synthetic; digit handshapes after SignWriting DGS numbers (signwriting 0.1.19, gsg.json)"


def _spell(shape: str, fingers: str = "up", palm: str = "forward", dx: float = 0.0, dy: float = 0.0,
           dz: float = 0.0) -> Hand:
    x, y, z = SPELL
    return Hand((x + dx, y + dy, z + dz), fingers, palm, shape)


def _letter(name: str, keys: list[Key], description: str, duration: float = 0.9) -> Sign:
    return Sign(GlossRef("fa", name), duration, tuple(keys), description, LETTER_SOURCE)


def _static_letter(name: str, shape: str | None = None, fingers: str = "up", palm: str = "forward",
                   note: str = "") -> Sign:
    h = _spell(shape or name, fingers, palm)
    keys = [Key(0.35, dom=h), Key(0.55, dom=h.moved(dx=-1.0))]
    what = f"letter {name}: handshape {shape or name}, fingers {fingers}, palm {palm}"
    return _letter(name, keys, what + (f"; {note}" if note else ""))


def finger_alphabet() -> list[Sign]:
    """fa:A..fa:Z, AUM, OUM, UUM, SCH, SS (DGS finger alphabet, one hand)."""
    out = []
    static = {
        "A": {}, "B": {}, "D": {}, "E": {}, "F": {}, "I": {}, "K": {}, "L": {}, "R": {}, "S": {},
        "U": {}, "V": {}, "W": {}, "Y": {}, "SCH": {},
        "C": {"palm": "in+forward"}, "O": {"palm": "in+forward"},
        "G": {"fingers": "in", "palm": "back"}, "H": {"fingers": "in", "palm": "back"},
        "M": {"fingers": "forward+down", "palm": "down"}, "N": {"fingers": "forward+down", "palm": "down"},
        "P": {"fingers": "forward+down", "palm": "down+in", "note": "K handshape pointing down"},
        "Q": {"fingers": "down+forward", "palm": "back+in", "note": "index and thumb pointing down"},
        "T": {"palm": "in+forward"}, "X": {"palm": "in"},
    }
    for name, kw in static.items():
        out.append(_static_letter(name, **kw))
    # J: I traces a hook downwards, turning the palm towards the signer.
    i0 = _spell("I")
    j1 = _spell("I", fingers="up+in", palm="back+in", dy=-6.0, dz=3.0)
    out.append(_letter("J", [Key(0.34, dom=i0), Key(0.69, dom=j1.moved(via=(i0.moved(dy=-5.0).pos,)))],
                       "letter J: handshape I, the little finger traces a J down and inwards", 1.02))
    # Z: the index draws a Z (signer's view: left to right, down to the left, left to right).
    z0 = _spell("Z", dy=4.0, dz=4.0)
    zpath = (z0.moved(dz=-8.0).pos, z0.moved(dy=-8.0).pos)
    out.append(_letter("Z", [Key(0.34, dom=z0), Key(0.84, dom=z0.moved(dy=-8.0, dz=-8.0, via=zpath))],
                       "letter Z: index handshape drawing a Z in the air", 1.16))
    # Umlauts: the base letter with a short downward movement (SignWriting adds a movement arrow).
    for name, base, palm in (("AUM", "A", "forward"), ("OUM", "O", "in+forward"), ("UUM", "U", "forward")):
        h = _spell(base, palm=palm)
        out.append(_letter(name, [Key(0.34, dom=h), Key(0.59, dom=h.moved(dy=-4.0, dx=-1.0))],
                           f"letter {base} with umlaut: handshape {base}, a short movement down", 0.92))
    # SS (sz): S handshape with a short sideways movement outwards.
    h = _spell("S")
    out.append(_letter("SS", [Key(0.34, dom=h), Key(0.59, dom=h.moved(dz=-5.0))],
                       "letter SS: handshape S, a short movement outwards", 0.92))
    return out


# -- numbers -------------------------------------------------------------------------------------------
def _digit_hands(d: int, base: tuple[float, float, float] = COUNT) -> tuple[Hand, Hand | None]:
    """Hands showing digit d (0..10): 1-5 one hand, 6-9 the left hand shows five, 10 both show five."""
    x, y, z = base
    if d == 0:
        return Hand(base, "up", "in", "num0"), None
    if d <= 5:
        return Hand(base, "up", "back", f"num{d}"), None
    dom_shape = "num5" if d == 10 else f"num{d - 5}"
    dom = Hand((x, y, z + 3.0), "up", "back", dom_shape)
    # the left hand beside it, nearer the midline, fingers up: 22 cm from the right hand's wrist, so
    # that the two hands touch at most, even when the right one twists or shakes towards it (tilted
    # in and 18 cm apart, the fingers of the two hands passed through each other by 2 cm)
    ndom = Hand((x, y, z + 25.0), "up", "back", "num5")
    return dom, ndom


def _number(name: str, dom: Hand, ndom: Hand | None, keys_after: list[tuple[float, dict]],
            description: str, duration: float, cls: str = "num") -> Sign:
    """A number sign: both hands reach their digits by 0.3 s, then the dominant hand moves.

    `keys_after` times are written as if the digits were reached at 0.25 s (they shift by 0.07 s).
    """
    keys = [Key(0.32, dom=dom, ndom=ndom)]
    for t, change in keys_after:
        keys.append(Key(t + 0.07, dom=dom.moved(**change)))
    return Sign(GlossRef(cls, name), duration + 0.14, tuple(keys), description, NUMBER_SOURCE)


def numbers() -> list[Sign]:
    out = []
    for d in range(0, 11):
        dom, ndom = _digit_hands(d)
        out.append(_number(str(d), dom, ndom, [(0.5, {"dx": -1.5})],
                           f"number {d}: digit handshape{'s' if ndom else ''}, held", 0.75))
    for d in range(1, 10):  # 11..19: the digit with a twist of the wrist, twice
        dom, ndom = _digit_hands(d)
        twist = {"palm": "back+in" if d else "in"}
        keys = [(0.38, {"fingers": "up+out", **twist}), (0.52, {}), (0.66, {"fingers": "up+out", **twist})]
        out.append(_number(str(10 + d), dom, ndom, keys + [(0.8, {})],
                           f"number {10 + d}: digit {d} with a twist of the wrist, twice", 1.05))
    for d in range(2, 10):  # tens: the digit shaken sideways twice
        dom, ndom = _digit_hands(d)
        keys = [(0.38, {"dz": -2.5}), (0.5, {"dz": 1.0}), (0.62, {"dz": -2.5}), (0.74, {})]
        out.append(_number(f"{d}0", dom, ndom, keys, f"number {d}0: digit {d} shaken sideways twice", 1.0))
    for d in range(2, 10):  # 22, 33, ...: the digit hops outwards
        dom, ndom = _digit_hands(d)
        hop = dom.moved(dy=3.0, dz=-4.0).pos
        keys = [(0.62, {"dz": -9.0, "via": (hop,)})]
        out.append(_number(f"{d}{d}", dom, ndom, keys,
                           f"number {d}{d}: digit {d} hopping outwards in an arc", 0.95))
    for d in range(1, 10):  # hundreds: the digit, then an arc forward and down
        dom, ndom = _digit_hands(d)
        arc = dom.moved(dx=-5.0, dy=2.0).pos
        keys = [(0.65, {"dx": -8.0, "dy": -5.0, "via": (arc,), "fingers": "up+forward"})]
        name = f"{d}00"
        out.append(_number(name, dom, ndom, keys,
                           f"number {name}: digit {d}, then an arc forward and down", 1.0))
    for d in range(1, 11):  # thousands: the digit, then a straight movement down
        dom, ndom = _digit_hands(d)
        keys = [(0.62, {"dy": -10.0, "dx": -2.0})]
        out.append(_number(f"{d}k", dom, ndom, keys,
                           f"number {d} thousand: digit {d}, then a movement down", 1.0))
    m = Hand(COUNT, "forward+down", "down", "M")
    arc = {"dx": -8.0, "dz": -4.0, "via": (m.moved(dx=-4, dy=3).pos,)}
    out.append(_number("MILLION", m, None, [(0.65, arc)],
                       "million: M handshape, palm down, an arc forward and outwards", 1.0))
    for d in range(1, 10):  # ordinals: the digit with a short flick forward
        dom, ndom = _digit_hands(d)
        keys = [(0.45, {"dx": -4.0, "dy": -2.0, "fingers": "up+forward+forward"}), (0.6, {"dx": -3.0})]
        out.append(_number(str(d), dom, ndom, keys, f"ordinal {d}.: digit {d} flicked forward", 0.85,
                           cls="num-ord"))
    return out


# -- lexical signs ---------------------------------------------------------------------------------------
def lexical() -> list[Sign]:
    out = []
    # PAUSENPOSITION: the rest pose, held.
    out.append(Sign(GlossRef("gest", "PAUSENPOSITION"), 0.5, (),
                    "rest pose: arms hanging relaxed beside the thighs, held"))
    # INDEX: the index points forward into signing space.
    p = Hand(NEUTRAL, "forward", "in+down", "index")
    out.append(Sign(GlossRef("signs", "INDEX"), 0.98,
                    (Key(0.36, dom=p), Key(0.51, dom=p.moved(dx=-5.0), hold=0.1)),
                    "INDEX: the index finger points forward into signing space"))
    # NICHT: upright index wagged from side to side, head shake, lowered brows.
    up = Hand((-28.0, 3.0, -9.0), (-0.3, 1.0, 0.0), "forward+in", "index")
    brows = {"browDownLeft": 0.7, "browDownRight": 0.7, "mouthFrownLeft": 0.25, "mouthFrownRight": 0.25}
    out.append(Sign(GlossRef("signs", "NICHT"), 1.2, (
        Key(0.32, dom=up, face=brows, head=(0.0, 0.0, 0.0)),
        Key(0.45, dom=up.moved(dz=5.0, fingers=(-0.3, 1.0, 0.3)), head=(14.0, 0.0, 0.0)),
        Key(0.59, dom=up.moved(dz=-5.0, fingers=(-0.3, 1.0, -0.3)), head=(-14.0, 0.0, 0.0)),
        Key(0.73, dom=up.moved(dz=4.0, fingers=(-0.3, 1.0, 0.25)), head=(12.0, 0.0, 0.0)),
        Key(0.85, dom=up, head=(0.0, 0.0, 0.0)),
    ), "NICHT: upright index wagged side to side, with a head shake and lowered brows"))
    # ZUG: both fists turn forward circles, half a turn apart, like the wheels of a train.
    keys = []
    centre = (-30.0, -8.0, -15.0)
    circle = [(0.0, 7.0), (-7.0, 0.0), (0.0, -7.0), (7.0, 0.0)]  # (dx, dy) around the centre
    for n, t in enumerate((0.3, 0.75, 1.2)):
        def at(k: int, side: int) -> tuple[float, float, float]:
            dx, dy = circle[k % 4]
            return (centre[0] + dx, centre[1] + dy, side * centre[2])
        phase = 0 if n == 0 else 4
        via_d = tuple(at(k, 1) for k in range(1, 4)) if n else ()
        via_n = tuple(at(k + 2, -1) for k in range(1, 4)) if n else ()
        keys.append(Key(t, dom=Hand(at(phase, 1), "forward", "in", "fist", via=via_d),
                        ndom=Hand(at(phase + 2, -1), "forward", "in", "fist", via=via_n)))
    out.append(Sign(GlossRef("signs", "ZUG"), 1.45, tuple(keys),
                    "ZUG: both fists beside the waist turn forward circles, half a turn apart"))
    # KOELN: both index fingers rise from the chest to above the head, like the cathedral's spires.
    lo = Hand((-27.0, 4.0, -9.0), "up", "in", "index")
    hi = lo.moved(dy=24.0, dx=1.0, dz=-4.0)
    out.append(Sign(GlossRef("signs", "KOELN"), 1.32, (
        Key(0.36, dom=lo, ndom=lo.mirrored()), Key(0.76, dom=hi, ndom=hi.mirrored(), hold=0.08),
    ), "KOELN: both index fingers rise side by side from the chest to above the head (the spires)"))
    # KOMMEN(-von-hinten): a flat hand beside the shoulder comes forward to the chest.
    behind = Hand((-4.0, 18.0, -30.0), "up", "in+forward", "flat")
    front = Hand((-30.0, 0.0, -10.0), "forward+up", "in+up", "flat",
                 via=((-16.0, 14.0, -24.0),))
    out.append(Sign(GlossRef("signs", "KOMMEN(-von-hinten)"), 1.24, (
        Key(0.36, dom=behind), Key(0.78, dom=front, hold=0.08),
    ), "KOMMEN (from behind): a flat hand moves from beside the shoulder forward to the chest"))
    return out


def all_signs() -> list[Sign]:
    signs = lexical() + finger_alphabet() + numbers()
    unknown = {k.dom.shape for s in signs for k in s.keys if k.dom} - set(HANDSHAPES)
    if unknown:
        raise ValueError(f"signs use unknown handshapes: {sorted(unknown)}")
    return signs
