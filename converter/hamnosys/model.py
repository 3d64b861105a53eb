"""A typed description of one HamNoSys sign: what the reader produces and the synthesiser consumes.

Directions are HamNoSys letter codes: u up, d down, l / r the signer's left / right, o out (away
from the body), i in (towards the body), combined ("uo" = up and out). Every part keeps the
positions (0-based, in code points of the HamNoSys text) of the symbols it came from.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Problem:
    """A symbol the reader could not interpret: its name, its position and why."""

    position: int
    symbol: str
    message: str

    def __str__(self) -> str:
        return f"{self.symbol} at position {self.position}: {self.message}"


@dataclass(frozen=True)
class FingerSpec:
    """Fingers (1 thumb .. 5 little finger) named after a base handshape, with their bending."""

    fingers: tuple[int, ...]
    bend: str | None = None  # straight, bent, hooked, doublebent, doublehooked; None: selected only


@dataclass(frozen=True)
class Handshape:
    base: str  # fist, flathand, finger2, finger23, finger23spread, finger2345, pinch12, pinchall,
    #            pinch12open, cee12, ceeall, ceeopen
    thumb: str | None = None  # out, across, open
    bend: str | None = None  # of the selected fingers: straight, bent, hooked, doublebent, doublehooked
    fingers: tuple[FingerSpec, ...] = ()
    between: Handshape | None = None  # "between this and that": the shape half way

    def describe(self) -> str:
        words = [self.base]
        if self.thumb:
            words.append(f"thumb {self.thumb}")
        if self.bend:
            words.append(self.bend)
        for f in self.fingers:
            words.append("+".join(FINGER_NAMES[k] for k in f.fingers) + (f" {f.bend}" if f.bend else ""))
        text = ", ".join(words)
        return f"between {text} and {self.between.describe()}" if self.between else text


FINGER_NAMES = {1: "thumb", 2: "index", 3: "middle", 4: "ring", 5: "little"}


@dataclass(frozen=True)
class Orientation:
    extfinger: str  # direction code; "" in a change that turns only the palm
    palm: str  # one of the 8 palm codes, relative to the extended finger direction; "" = unchanged
    extfinger_between: str | None = None
    palm_between: str | None = None

    def describe(self) -> str:
        ext = self.extfinger + (f"/{self.extfinger_between}" if self.extfinger_between else "")
        palm = self.palm + (f"/{self.palm_between}" if self.palm_between else "")
        return f"fingers {ext}, palm {palm}"


@dataclass(frozen=True)
class HandConfig:
    """Handshape and orientation of one hand (either may be missing in a change)."""

    handshape: Handshape | None = None
    orientation: Orientation | None = None


@dataclass(frozen=True)
class HandSite:
    """A part of a hand: `part` (palm, handback, thumbside, pinkyside, wristback, wristpulse,
    thumbball, or a finger part: fingertip, fingernail, fingerpad, fingermidjoint, fingerbase,
    fingerside) of `fingers` (1..5; empty = the hand as a whole)."""

    part: str | None = None
    fingers: tuple[int, ...] = ()
    between: HandSite | None = None  # "this part between that": the place half way
    face: str | None = None  # a finger part's side: palm, handback, thumbside, pinkyside

    def describe(self) -> str:
        fingers = "+".join(FINGER_NAMES[k] for k in self.fingers)
        text = " ".join(w for w in (fingers, self.part or ("" if fingers else "hand"), self.face or "") if w)
        return f"{text} to {self.between.describe()}" if self.between else text


@dataclass(frozen=True)
class Location:
    """Where a hand is. `site`: a body site (head .. belowstomach, neutralspace, upperarm, elbow,
    elbowinside, lowerarm) or None when the place is on the other hand (`hand` set).
    `side`: "at" (hamlrat: the dominant side of the site) or "beside" (hamlrbeside: beside it);
    `between`: a second location, the place is half way; `contact`: close, touch, interlock, cross,
    armextended, behind, brushing; `own`: the part of the moving hand that is placed there."""

    site: str | None = None
    side: str | None = None
    hand: HandSite | None = None
    between: Location | None = None
    contact: str | None = None
    own: HandSite | None = None

    def describe(self) -> str:
        place = self.site or (f"other hand's {self.hand.describe()}" if self.hand else "neutral space")
        if self.side:
            place = f"{place} ({'dominant side' if self.side == 'at' else 'beside'})"
        if self.between:
            place = f"between {place} and {self.between.describe()}"
        if self.own:
            place = f"{self.own.describe()} at {place}"
        return f"{self.contact} {place}" if self.contact else place


@dataclass(frozen=True)
class Movement:
    """One movement. kind: straight, circle, wrist (nodding, swinging, twisting, stircw, stirccw),
    fingerplay, change (hand-internal: `change` gives the new handshape/orientation), target
    (to `target`, a location), hold (hamnomotion)."""

    kind: str
    direction: str | None = None  # straight: the direction; circle: the axis
    size: str | None = None  # small, large
    arc: str | None = None  # straight: bulges l / u / r / d
    path: str | None = None  # wavy, zigzag
    ellipse: str | None = None  # circle: the ellipse's long axis; wavy/zigzag: the plane of the waves
    manner: tuple[str, ...] = ()  # fast, slow, tense, rest, halt
    motion: str | None = None  # wrist / finger movement name
    change: HandConfig | None = None
    change_other: HandConfig | None = None  # a change of the non-dominant hand given with it
    direction_between: str | None = None  # straight: half way between `direction` and this
    target: Location | None = None
    clock: tuple[str, ...] = ()  # circle start / end clock positions
    grow: str | None = None  # increasing, decreasing
    positions: tuple[int, ...] = ()

    def describe(self) -> str:
        if self.kind == "straight":
            text = f"move {self.direction}"
        elif self.kind == "circle":
            text = f"circle about {self.direction}"
        elif self.kind in ("wrist", "fingerplay"):
            text = self.motion or self.kind
        elif self.kind == "change":
            parts = [p.describe() for p in (self.change.handshape, self.change.orientation) if p]
            text = "change to " + "; ".join(parts)
        elif self.kind == "target":
            text = f"to {self.target.describe()}"
        else:
            text = self.kind
        extras = [
            self.size,
            self.arc and f"arc {self.arc}",
            self.path,
            self.ellipse and "ellipse",
            *self.manner,
            self.grow,
        ]
        if self.target and self.kind != "target":
            extras.append(f"to {self.target.describe()}")
        return text + "".join(f", {e}" for e in extras if e)


@dataclass(frozen=True)
class Action:
    """A tree of movements. kind: "move" (one Movement), "seq" (one after the other), "par" (at the
    same time), "split" (dominant does `items[0]`, non-dominant `items[1]`), "fusion" (one fluid
    movement), "shift" (the action before it is repeated, each time displaced by `items`).
    `repeat`: fromstart, fromstartseveral, continue, continueseveral, reverse (applies to the whole
    action)."""

    kind: str
    items: tuple[Action, ...] = ()
    movement: Movement | None = None
    repeat: tuple[str, ...] = ()
    alternating: bool = False

    def describe(self) -> str:
        if self.kind == "move":
            text = self.movement.describe()
        elif self.kind == "shift":
            text = "displaced by " + " then ".join(i.describe() for i in self.items)
        elif self.kind == "split":
            text = f"dominant: {self.items[0].describe()}; non-dominant: {self.items[1].describe()}"
        else:
            joiner = " then " if self.kind == "seq" else " while " if self.kind == "par" else " + "
            text = joiner.join(i.describe() for i in self.items)
            text = f"({text})" if len(self.items) > 1 else text
        if self.repeat:
            text += " " + ", ".join(f"repeated {r}" for r in self.repeat)
        if self.alternating:
            text += ", alternating"
        return text


@dataclass(frozen=True)
class NonManual:
    """A non-manual component from SiGML (`<hamnosys_nonmanual>`): tier and tag, e.g. ("head", "NO")."""

    tier: str
    tag: str


@dataclass(frozen=True)
class SignDescription:
    """One sign: symmetry, the hands' initial configuration and location, then the actions."""

    text: str  # the HamNoSys 4 Unicode text it was read from
    dominant: HandConfig
    nondominant: HandConfig | None = None  # given for two-handed signs (or implied by symmetry)
    symmetry: str | None = None  # "lr" (mirrored), "par" (parallel)
    symmetry_modifiers: tuple[str, ...] = ()
    alternating: bool = False
    location: Location | None = None  # dominant hand
    nondominant_location: Location | None = None
    relation: Location | None = None  # the dominant hand placed at the other hand (hand = its part)
    actions: tuple[Action, ...] = ()
    nonmanual: tuple[NonManual, ...] = ()
    problems: tuple[Problem, ...] = field(default=())  # symbols not interpreted (unsupported)
    gloss: str | None = None
    continuation: SignDescription | None = None  # the next part of a compound (top-level hamplus)

    @property
    def complete(self) -> bool:
        """Every symbol was interpreted."""
        return not self.problems

    @property
    def two_handed(self) -> bool:
        return self.symmetry is not None or self.nondominant is not None

    def describe(self) -> str:
        parts = []
        if self.symmetry:
            parts.append(
                ("mirrored" if self.symmetry == "lr" else "parallel")
                + " two-handed"
                + (", alternating" if self.alternating else "")
            )
        d = self.dominant
        parts.append("; ".join(p.describe() for p in (d.handshape, d.orientation) if p))
        if self.nondominant is not None:
            n = self.nondominant
            parts.append("other hand: " + "; ".join(p.describe() for p in (n.handshape, n.orientation) if p))
        if self.location:
            parts.append("at " + self.location.describe())
        if self.nondominant_location:
            parts.append("other hand at " + self.nondominant_location.describe())
        if self.relation:
            parts.append("at the other hand: " + self.relation.describe())
        parts += [a.describe() for a in self.actions]
        parts += [f"{m.tier} {m.tag}" for m in self.nonmanual]
        text = "; ".join(p for p in parts if p)
        return f"{text}; then {self.continuation.describe()}" if self.continuation else text
