"""A sign description -> key poses of both hands (the demo compiler's `spec.Sign`).

The sign goes rest -> preparation (the hands reach the initial configuration and location) -> the
stroke (the actions, one segment each) -> a short hold -> retraction -> rest. Positions are wrist
targets in the MMS torso frame; a location is reached with the hand's contact point (the named hand
part, or the point of the hand nearest the body site) at the site's surface, at a distance set by the
contact (touch, close, none). Timing and sizes are typical values for a citation-form sign
(`TIMING`, `SIZE`); repetitions, fast/slow and small/large scale them.

Two hands: a symmetric sign (hamsymmlr / hamsymmpar) gives the non-dominant hand the mirrored
configuration and location; its movements are mirrored (lr) or parallel (par), and with
hamalternatingmotion in opposite phase. Otherwise the non-dominant hand holds its own configuration
and does what a two-handed split (par(... plus ...)) gives it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ...dictionary.demo.compile import REST, Rig, orientation_matrix
from ...dictionary.demo.handshapes import Handshape
from ...dictionary.demo.spec import Hand, Key, Sign
from ...gloss import GlossRef
from ..model import Action, HandConfig, Location, Movement, Orientation, SignDescription
from .body import BodyModel
from .hand_points import hand_points
from .handshapes import synth_handshape

# HamNoSys direction letters -> torso frame (+x back, +y up, +z the signer's left)
_LETTER = {"u": (0, 1, 0), "d": (0, -1, 0), "l": (0, 0, 1), "r": (0, 0, -1), "o": (-1, 0, 0), "i": (1, 0, 0)}
TIMING = {
    "prep": 0.40,
    "start_hold": 0.06,
    "end_hold": 0.10,
    "retract": 0.40,
    "straight": 0.32,
    "circle": 0.55,
    "wrist": 0.36,
    "fingerplay": 0.5,
    "change": 0.26,
    "hold": 0.2,
    "return": 0.24,
}
SIZE = {"straight": 0.12, "circle": 0.045, "wrist": 28.0}  # metres, metres (radius), degrees
SCALE = {"small": 0.5, None: 1.0, "large": 1.7}
TIME_SCALE = {"small": 0.8, None: 1.0, "large": 1.25}
MANNER = {"fast": 0.7, "slow": 1.5, "tense": 1.2, "halt": 0.9}
DISTANCE = {
    "touch": 0.004,
    "brushing": 0.004,
    "interlock": -0.01,
    "cross": 0.0,
    "close": 0.03,
    "behind": 0.05,
    "armextended": 0.45,
}
NEAR = {"head": 0.10, "trunk": 0.22, "space": 0.0}  # no contact given: in front of the site
SIDE_GAP = 0.05  # symmetric hands at a midline site: each this far from the midline


class UnsupportedSignError(ValueError):
    """A part of the description the synthesiser cannot make (the message says which)."""


def vector(code: str, between: str | None = None) -> np.ndarray:
    """Unit torso-frame vector of a HamNoSys direction code ("uo", "l", ...)."""

    def one(c: str) -> np.ndarray:
        v = np.zeros(3)
        for ch in c:
            if ch not in _LETTER:
                raise UnsupportedSignError(f"unknown direction letter {ch!r} in {c!r}")
            v += _LETTER[ch]
        return v / np.linalg.norm(v)

    v = one(code)
    if between:
        v = v + one(between)
    return v / np.linalg.norm(v)


def _swing(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation matrix of the minimal turn from unit a to unit b (about up when they are opposite)."""
    c = float(np.dot(a, b))
    if c < -0.999:
        return np.diag([-1.0, 1.0, -1.0])  # half a turn about the vertical
    v = np.cross(a, b)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


FORWARD = np.array([-1.0, 0.0, 0.0])


def palm_vector(fingers: np.ndarray, palm: str, palm_between: str | None = None) -> np.ndarray:
    """HamNoSys palm orientation: the 8 codes name where the palm faces for a hand whose fingers point
    out (forwards): u / d up, down, l / r left, right. For other finger directions the same turn that
    carries "out" onto the fingers carries the palm along (fingers up with palm d: palm forwards)."""
    p = vector(palm, palm_between)
    out = _swing(FORWARD, fingers) @ p
    out = out - np.dot(out, fingers) * fingers
    return out / np.linalg.norm(out)


MIRROR = np.array([1.0, 1.0, -1.0])


@dataclass(frozen=True)
class State:
    pos: np.ndarray  # wrist, torso frame, metres
    fingers: np.ndarray  # unit
    palm: np.ndarray  # unit, perpendicular to fingers
    shape: Handshape
    via: tuple[np.ndarray, ...] = ()

    @property
    def matrix(self) -> np.ndarray:
        return orientation_matrix(self.fingers, self.palm)

    def moved(self, d: np.ndarray, via: tuple[np.ndarray, ...] = ()) -> State:
        return replace(self, pos=self.pos + d, via=via)


@dataclass(frozen=True)
class Seg:
    """One segment of a hand's track: its duration and the state at its end."""

    duration: float
    state: State


@dataclass(frozen=True)
class Side:
    """How one hand reads the description: its name on the rig and how directions map for it."""

    name: str  # right | left
    move: np.ndarray  # multiplies movement directions (mirror for the lr-symmetric left hand)
    orient: np.ndarray  # multiplies orientation directions (mirror for any symmetric left hand)
    phase: float = 1.0  # -1: alternating (opposite phase)


class Planner:
    def __init__(self, rig: Rig, body: BodyModel) -> None:
        self.rig = rig
        self.body = body

    # -- configuration -------------------------------------------------------------------------------
    def orientation(
        self, o: Orientation, side: Side, prev: State | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        f = vector(o.extfinger, o.extfinger_between) * side.orient if o.extfinger else prev.fingers
        if o.palm:
            p = (
                palm_vector(
                    vector(o.extfinger, o.extfinger_between) if o.extfinger else prev.fingers * side.orient,
                    o.palm,
                    o.palm_between,
                )
                * side.orient
            )
        else:  # the fingers turn, the palm keeps its relation to them
            turn = _swing(prev.fingers, f)
            p = turn @ prev.palm
        p = p - np.dot(p, f) * f
        return f, p / np.linalg.norm(p)

    def config(self, c: HandConfig, side: Side, prev: State | None = None) -> State:
        if c.handshape is None and prev is None:
            raise UnsupportedSignError("a hand without a handshape")
        shape = synth_handshape(c.handshape) if c.handshape is not None else prev.shape
        if c.orientation is None:
            if prev is None:
                raise UnsupportedSignError("a hand without an orientation")
            f, p = prev.fingers, prev.palm
        else:
            f, p = self.orientation(c.orientation, side, prev)
        pos = prev.pos if prev is not None else np.zeros(3)
        return State(pos, f, p, shape)

    # -- places --------------------------------------------------------------------------------------
    def contact_point(self, s: State, side: str, own, normal: np.ndarray) -> np.ndarray:
        """Hand-frame point of the hand that meets a surface with outward `normal` (torso frame)."""
        hp = hand_points(self.rig, side, s.shape)
        p = hp.site(own)
        if p is not None:
            return p
        depth = (s.matrix @ hp.cloud.T).T @ normal  # how far each point sticks out along the normal
        return hp.cloud[int(np.argmin(depth))]

    def site(self, loc: Location, side: Side) -> tuple[np.ndarray, np.ndarray, str]:
        if loc.site is None:
            s = self.body.site("neutralspace", None, side.name)
            return s.point, s.normal, s.region
        if loc.site in ("upperarm", "elbow", "elbowinside", "lowerarm"):
            raise UnsupportedSignError(f"arm location {loc.site} (needs the other arm's pose)")
        s = self.body.site(loc.site, loc.side, side.name)
        p, n, region = s.point, s.normal, s.region
        if loc.between is not None and loc.between.site is not None:
            p2, n2, r2 = self.site(loc.between, side)
            p, n = (p + p2) / 2, (n + n2) / np.linalg.norm(n + n2)
            region = region if region == r2 else "trunk"
        return p, n, region

    def place(
        self, s: State, loc: Location | None, side: Side, other: State | None, symmetric: bool
    ) -> State:
        """The state with its wrist where `loc` puts the hand."""
        if loc is None:
            loc = Location()
        if loc.hand is not None:
            if other is None:
                raise UnsupportedSignError("a place on the other hand in a one-handed sign")
            other_side = "left" if side.name == "right" else "right"
            hp = hand_points(self.rig, other_side, other.shape)
            m = other.matrix
            q = hp.site(loc.hand)
            q = np.zeros(3) if q is None else q
            point = other.pos + m @ q
            normal = m @ hp.normal(loc.hand)
            dist = DISTANCE.get(loc.contact or "", 0.05)
        else:
            point, normal, region = self.site(loc, side)
            if loc.contact is None and region == "space" and loc.site is None:
                dist = 0.0
            else:
                dist = DISTANCE.get(loc.contact or "", NEAR[region])
            if symmetric and loc.side is None and abs(point[2]) < 0.03:
                point = point + np.array([0.0, 0.0, SIDE_GAP * (1 if side.name == "left" else -1)])
        own = self.contact_point(s, side.name, loc.own, normal)
        wrist = point + normal * dist - s.matrix @ own
        return replace(s, pos=wrist, via=())

    def touching_each_other(self, dom: State, ndom: State, contact: str) -> tuple[State, State]:
        """Symmetric hands brought together at the midline (their nearest points meet)."""
        gap = max(DISTANCE.get(contact, 0.004), 0.0)
        out = []
        for s, name, sign in ((dom, "right", 1.0), (ndom, "left", -1.0)):
            cloud = (s.matrix @ hand_points(self.rig, name, s.shape).cloud.T).T + s.pos
            inner = cloud[:, 2].max() if sign > 0 else -cloud[:, 2].min()  # towards the midline
            out.append(s.moved(np.array([0.0, 0.0, -sign * (inner + gap / 2)])))
        return out[0], out[1]

    # -- movements -----------------------------------------------------------------------------------
    def movement(self, m: Movement, s: State, side: Side, other: State | None) -> list[Seg]:
        size = SCALE[m.size]
        t = TIME_SCALE[m.size] * float(np.prod([MANNER.get(k, 1.0) for k in m.manner]))
        if m.kind == "straight":
            d = vector(m.direction, m.direction_between) * side.move * side.phase
            length = SIZE["straight"] * size
            end = s.moved(d * length)
            via = self._path(m, s.pos, end.pos, d, length, side)
            segs = [Seg(TIMING["straight"] * t, replace(end, via=via))]
        elif m.kind == "circle":
            segs = [Seg(TIMING["circle"] * t, self._circle(m, s, side, SIZE["circle"] * size))]
        elif m.kind == "wrist":
            segs = self._wrist(m, s, side, size, t)
        elif m.kind == "fingerplay":
            segs = self._fingerplay(s, t)
        elif m.kind == "change":
            change = m.change if side.name == "right" or m.change_other is None else m.change_other
            segs = [Seg(TIMING["change"] * t, self.config(change, side, s))]
        elif m.kind == "hold":
            segs = [Seg(TIMING["hold"] * t, replace(s, via=()))]
        elif m.kind == "target":
            segs = []
        else:
            raise UnsupportedSignError(f"{m.kind} movements")
        if m.target is not None:
            segs = self._to_target(m.target, segs, s, side, other, t)
        if m.change is not None and m.kind != "change":
            raise UnsupportedSignError("a change inside another movement")
        return segs

    def _to_target(
        self, loc: Location, segs: list[Seg], s: State, side: Side, other: State | None, t: float
    ) -> list[Seg]:
        last = segs[-1].state if segs else s
        if loc.site is None and loc.hand is None and loc.between is None:
            if other is None:  # "moves ... and touches": the end is where it touches, already there
                return segs or [Seg(TIMING["hold"], last)]
            loc = Location(hand=None, contact=loc.contact)
            return segs or [Seg(TIMING["hold"], last)]
        target = self.place(last, loc, side, other, symmetric=False)
        if segs:  # the movement ends at the target: keep its path's shape, end there
            d = target.pos - last.pos
            st = segs[-1].state
            via = tuple(v + d * (k + 1) / (len(st.via) + 1) for k, v in enumerate(st.via))
            return segs[:-1] + [Seg(segs[-1].duration, replace(st, pos=target.pos, via=via))]
        dist = float(np.linalg.norm(target.pos - s.pos))
        return [Seg(float(np.clip(dist / 0.45, 0.18, 0.45)) * t, target)]

    def _path(
        self, m: Movement, a: np.ndarray, b: np.ndarray, d: np.ndarray, length: float, side: Side
    ) -> tuple[np.ndarray, ...]:
        if m.arc:
            bulge = vector(m.arc) * side.move
            bulge = bulge - np.dot(bulge, d) * d
            if np.linalg.norm(bulge) < 1e-6:
                raise UnsupportedSignError(f"an arc {m.arc} along the movement {m.direction}")
            bulge /= np.linalg.norm(bulge)
            return ((a + b) / 2 + bulge * 0.3 * length,)
        if m.path:
            across = (
                vector({"h": "l", "v": "u", "ur": "ur", "ul": "ul"}.get(m.ellipse or "", "u")) * side.move
            )
            across = across - np.dot(across, d) * d
            if np.linalg.norm(across) < 1e-6:
                across = np.cross(d, [0.0, 0.0, 1.0])
            across /= np.linalg.norm(across)
            n = 6 if m.path == "wavy" else 4
            amp = 0.022 if m.path == "wavy" else 0.03
            return tuple(
                a + (b - a) * (k + 0.5) / n + across * amp * (1 if k % 2 == 0 else -1) for k in range(n)
            )
        return ()

    def _circle(self, m: Movement, s: State, side: Side, radius: float) -> State:
        axis = vector(m.direction) * side.move
        start = np.array([0.0, -1.0, 0.0])  # the hand starts at the circle's lowest point
        if abs(np.dot(start, axis)) > 0.9:
            start = np.array([1.0, 0.0, 0.0])
        start = start - np.dot(start, axis) * axis
        start /= np.linalg.norm(start)
        centre = s.pos - start * radius * side.phase
        other = np.cross(axis, start)
        stretch = 1.0
        if m.ellipse:
            stretch = 0.55
        turns = 1.0
        angles = np.linspace(0.0, 2 * np.pi * turns, 9)[1:-1]
        via = tuple(
            centre + radius * side.phase * (np.cos(a) * start + stretch * np.sin(a) * other) for a in angles
        )
        return replace(s, via=via)

    def _turned(self, s: State, axis: np.ndarray, degrees: float) -> State:
        th = np.radians(degrees)
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        r = np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * k @ k
        return replace(s, fingers=r @ s.fingers, palm=r @ s.palm, via=())

    def _wrist(self, m: Movement, s: State, side: Side, size: float, t: float) -> list[Seg]:
        amp = SIZE["wrist"] * size * side.phase
        lateral = np.cross(s.fingers, s.palm)
        if m.motion == "nodding":  # flexion / extension: about the hand's lateral axis
            axis = lateral
        elif m.motion == "swinging":  # side to side: about the palm normal
            axis = s.palm
        elif m.motion == "twisting":  # the forearm turns: about the finger direction
            axis, amp = s.fingers, amp * 1.6
        elif m.motion in ("stircw", "stirccw"):
            circle = Movement("circle", direction="o" if m.motion == "stircw" else "i", size="small")
            return [Seg(TIMING["circle"] * 0.8 * t, self._circle(circle, s, side, 0.02))]
        else:
            raise UnsupportedSignError(f"wrist movement {m.motion}")
        half = TIMING["wrist"] * t / 2
        return [Seg(half, self._turned(s, axis, amp)), Seg(half, replace(s, via=()))]

    def _fingerplay(self, s: State, t: float) -> list[Seg]:
        """Fingers wiggling: index and ring, then middle and little, bend in turn."""
        segs = []
        base = s.shape
        for k in range(4):
            curls = [tuple(c) for c in base.fingers]
            for f in (0, 2) if k % 2 == 0 else (1, 3):
                curls[f] = tuple(
                    min(v + add, 100.0) for v, add in zip(curls[f], (30.0, 25.0, 15.0), strict=True)
                )
            segs.append(
                Seg(
                    TIMING["fingerplay"] * t / 4,
                    replace(s, shape=replace(base, fingers=tuple(curls)), via=()),
                )
            )
        segs.append(Seg(TIMING["fingerplay"] * t / 4, replace(s, via=())))
        return segs

    # -- actions -------------------------------------------------------------------------------------
    def action(self, a: Action, s: State, side: Side, other: State | None, which: int) -> list[Seg]:
        """Segments of one hand (which: 0 dominant, 1 non-dominant) for an action from state s."""
        side = replace(side, phase=-side.phase) if a.alternating and which == 1 else side
        if a.kind == "move":
            segs = self.movement(a.movement, s, side, other)
        elif a.kind == "split":
            segs = self.action(a.items[which], s, side, other, which) if len(a.items) > which else []
        elif a.kind in ("seq", "fusion"):
            segs, cur = [], s
            for item in a.items:
                part = self.action(item, cur, side, other, which)
                segs += part
                cur = part[-1].state if part else cur
        elif a.kind == "par":
            segs = self._par([self.action(i, s, side, other, which) for i in a.items], s)
        elif a.kind == "shift":
            segs = []  # handled by `actions` (it repeats what came before)
        else:
            raise UnsupportedSignError(f"{a.kind} actions")
        return self._repeat(a, segs, s, side, other, which)

    def _par(self, tracks: list[list[Seg]], s: State) -> list[Seg]:
        """Movements at the same time: one segment reaching every end (displacements add up)."""
        tracks = [t for t in tracks if t]
        if not tracks:
            return []
        end = s
        d = np.zeros(3)
        via: tuple[np.ndarray, ...] = ()
        duration = 0.0
        for tr in tracks:
            last = tr[-1].state
            d = d + (last.pos - s.pos)
            duration = max(duration, sum(g.duration for g in tr))
            if not np.allclose(last.fingers, s.fingers) or not np.allclose(last.palm, s.palm):
                end = replace(end, fingers=last.fingers, palm=last.palm)
            if last.shape != s.shape:
                end = replace(end, shape=last.shape)
            if len(tr) == 1 and last.via and not via:
                via = last.via
        others = d - (tracks[0][-1].state.pos - s.pos) if via else d
        via = tuple(v + others * (k + 1) / (len(via) + 1) for k, v in enumerate(via))
        return [Seg(duration, replace(end, pos=s.pos + d, via=via))]

    def _repeat(
        self, a: Action, segs: list[Seg], s: State, side: Side, other: State | None, which: int
    ) -> list[Seg]:
        out = list(segs)
        for rep in a.repeat:
            if not segs:
                break
            end = out[-1].state
            count = 3 if rep.endswith("several") else 2
            if rep.startswith("fromstart"):
                back = Seg(TIMING["return"], replace(s, via=()))
                out = out + [back] + segs * (count - 1)
            elif rep.startswith("continue"):
                d = end.pos - s.pos
                for k in range(1, count):
                    out += [
                        Seg(g.duration, g.state.moved(d * k, tuple(v + d * k for v in g.state.via)))
                        for g in segs
                    ]
            elif rep == "reverse":
                back = list(
                    reversed(
                        [
                            Seg(g.duration, st)
                            for g, st in zip(segs, [s] + [g.state for g in segs[:-1]], strict=True)
                        ]
                    )
                )
                out = out + [Seg(g.duration, replace(g.state, via=())) for g in back]
            else:
                raise UnsupportedSignError(f"repetition {rep}")
        return out

    def actions(
        self,
        acts: tuple[Action, ...],
        dom: State,
        ndom: State | None,
        sides: tuple[Side, Side],
        symmetric: bool,
    ) -> tuple[list[Seg], list[Seg]]:
        """Both hands' tracks for a list of actions; the hands wait for each other at each action."""
        tracks: tuple[list[Seg], list[Seg]] = ([], [])
        cur = [dom, ndom]
        history: list[tuple[list[Seg], list[Seg]]] = []
        for a in acts:
            if a.kind == "shift":
                if not history:
                    raise UnsupportedSignError("a displaced repetition with nothing before it")
                count = 3 if any(r.endswith("several") for r in a.repeat) else 2
                prev = history[-1]
                for k in range(1, count):
                    for hand in (0, 1):
                        if cur[hand] is None:
                            continue
                        shift_segs = []
                        for item in a.items:
                            shift_segs += self.action(item, cur[hand], sides[hand], cur[1 - hand], hand)
                        # the previous action again, displaced k times by where the shift goes
                        d = (shift_segs[-1].state.pos - cur[hand].pos) if shift_segs else np.zeros(3)
                        moved = [Seg(g.duration, g.state.moved(d * k, tuple(v + d * k for v in g.state.via)))
                                 for g in prev[hand]]
                        tracks[hand].extend(moved)
                        if moved:
                            cur[hand] = moved[-1].state
                continue
            both = symmetric or (a.kind == "split") or self._has_split(a)
            step: list[list[Seg]] = [[], []]
            step[0] = self.action(a, cur[0], sides[0], cur[1], 0)
            if cur[1] is not None and both:
                step[1] = self.action(a, cur[1], sides[1], cur[0], 1)
            length = [sum(g.duration for g in st) for st in step]
            total = max(length)
            for hand in (0, 1):
                if cur[hand] is None:
                    continue
                st = step[hand]
                if not st:
                    st = [Seg(total, replace(cur[hand], via=()))] if total > 0 else []
                elif length[hand] < total - 1e-6:
                    k = total / length[hand]
                    st = [Seg(g.duration * k, g.state) for g in st]
                tracks[hand].extend(st)
                if st:
                    cur[hand] = st[-1].state
            history.append((step[0], step[1]))
        return tracks

    def _has_split(self, a: Action) -> bool:
        return a.kind == "split" or any(self._has_split(i) for i in a.items)


def _sides(desc: SignDescription) -> tuple[Side, Side]:
    dom = Side("right", np.ones(3), np.ones(3))
    if desc.symmetry == "lr":
        ndom = Side("left", MIRROR, MIRROR, -1.0 if desc.alternating else 1.0)
    elif desc.symmetry == "par":
        ndom = Side("left", np.ones(3), MIRROR, -1.0 if desc.alternating else 1.0)
    else:
        ndom = Side("left", np.ones(3), np.ones(3))
    return dom, ndom


def plan_part(
    planner: Planner, desc: SignDescription, start: tuple[State | None, State | None] | None
) -> tuple[State, State | None, list[Seg], list[Seg]]:
    """Initial states of both hands and their tracks for one part of a (compound) sign."""
    if desc.symmetry_modifiers:
        raise UnsupportedSignError("symmetry modifiers " + " ".join(desc.symmetry_modifiers))
    sides = _sides(desc)
    symmetric = desc.symmetry is not None
    dom = planner.config(desc.dominant, sides[0])
    ndom = None
    if desc.nondominant is not None:
        nd = desc.nondominant
        if symmetric and (nd.handshape is None or nd.orientation is None):
            base = HandConfig(
                nd.handshape or desc.dominant.handshape, nd.orientation or desc.dominant.orientation
            )
            nd = base
        ndom = planner.config(
            nd,
            sides[1]
            if not symmetric or desc.nondominant.orientation is None
            else Side("left", sides[1].move, np.ones(3)),
        )
    elif symmetric:
        ndom = planner.config(desc.dominant, sides[1])
    rel = desc.relation
    if ndom is not None and rel is not None and rel.hand is not None:
        # the non-dominant hand at the pair's place; the dominant hand at its part
        ndom = planner.place(
            ndom, desc.nondominant_location or desc.location, sides[1], None, symmetric=False
        )
        dom = planner.place(dom, rel, sides[0], ndom, symmetric=False)
    else:
        dom = planner.place(dom, desc.location, sides[0], ndom, symmetric)
        if ndom is not None:
            if desc.nondominant_location is not None:
                ndom = planner.place(ndom, desc.nondominant_location, sides[1], dom, symmetric)
            elif symmetric:
                ndom = planner.place(ndom, desc.location, sides[1], dom, symmetric)
            else:
                ndom = planner.place(ndom, None, sides[1], dom, symmetric=True)
        if ndom is not None and rel is not None and rel.contact is not None:
            dom, ndom = planner.touching_each_other(dom, ndom, rel.contact)
    tracks = planner.actions(desc.actions, dom, ndom, sides, symmetric)
    return dom, ndom, tracks[0], tracks[1]


def _hand(s: State, via: bool = True) -> Hand:
    cm = tuple(float(v) for v in s.pos * 100.0)
    return Hand(
        cm,
        tuple(float(v) for v in s.fingers),
        tuple(float(v) for v in s.palm),
        s.shape,
        via=tuple(tuple(float(x) for x in v * 100.0) for v in s.via) if via else (),
    )


REST_CM = np.array(REST.pos)  # the demo dictionary's rest pose (wrist, torso frame, cm)
MAX_SPEED = 1.9  # m/s: the fastest wrist speed a key interval may ask for (a signer's, with margin)
MIN_JERK_PEAK = 1.875  # peak / mean speed of a minimum-jerk movement
CLEAR_X = -27.0  # cm: preparation and retraction pass at least this far in front of the body


def _clear_point(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """A point between a and b (cm) in front of the body, so the hand does not sweep through it."""
    mid = (a + b) / 2
    return (float(min(mid[0], CLEAR_X)), float(mid[1]), float(mid[2]))


def plan_sign(
    desc: SignDescription,
    rig: Rig,
    body: BodyModel,
    gloss: GlossRef,
    source: str = "",
    on_state: Callable[[str, State], object] | None = None,
) -> Sign:
    """The key poses of a whole sign (all parts of a compound), rest to rest."""
    planner = Planner(rig, body)
    events: list[tuple[float, State | None, State | None, bool]] = []  # (gap before, dom, ndom, travel)
    part: SignDescription | None = desc
    first = True
    while part is not None:
        dom, ndom, track_d, track_n = plan_part(planner, part, None)
        if on_state is not None and first:
            on_state("start", dom)
        events.append((TIMING["prep"] if first else 0.3, dom, ndom, True))
        events.append((TIMING["start_hold"], None, None, False))
        times_d = np.cumsum([g.duration for g in track_d]) if track_d else np.zeros(0)
        times_n = np.cumsum([g.duration for g in track_n]) if track_n else np.zeros(0)
        last = 0.0
        for tt in sorted(set(np.round(np.concatenate([times_d, times_n]), 4))):
            events.append((float(tt) - last, _at(track_d, times_d, tt), _at(track_n, times_n, tt), False))
            last = float(tt)
        events.append((TIMING["end_hold"], None, None, False))
        part = part.continuation
        first = False
    keys = _timed_keys(events)
    # Retraction: by a point in front of the body, then to rest.
    last_dom = next(k.dom for k in reversed(keys) if k.dom is not None)
    last_ndom = next((k.ndom for k in reversed(keys) if k.ndom is not None), None)
    back = TIMING["retract"] * 0.45
    gap = max(back, _needed(np.array(last_dom.pos), np.array(_clear_point(np.array(last_dom.pos), REST_CM))))
    t = keys[-1].t + gap

    # At the clear point the hand already has the rest orientation and shape: the last leg to rest
    # only lowers it (turning it there would sweep the fingers through the thigh).
    def dropped(h: Hand, rest: Hand) -> Hand:
        return replace(rest, pos=_clear_point(np.array(h.pos), np.array(rest.pos)))

    keys.append(
        Key(
            t,
            dom=dropped(last_dom, REST),
            ndom=None if last_ndom is None else dropped(last_ndom, REST.mirrored()),
        )
    )
    duration = t + max(TIMING["retract"] * 0.55, _needed(np.array(keys[-1].dom.pos), REST_CM))
    keys = _nonmanual(desc, keys)
    return Sign(gloss, duration, tuple(keys), desc.describe(), source)


# SiGML non-manual tags the synthesiser makes: face weights (ARKit) held over the stroke, head
# movements as alternating key values (turn, pitch, tilt in degrees).
FACE_TAGS = {
    ("eyebrows", "RB"): {"browInnerUp": 0.6, "browOuterUpLeft": 0.5, "browOuterUpRight": 0.5},
    ("eyebrows", "FU"): {"browDownLeft": 0.6, "browDownRight": 0.6},
}
HEAD_TAGS = {
    ("head", "NO"): (0.0, 9.0, 0.0),
    ("head", "SH"): (12.0, 0.0, 0.0),
    ("head", "NE"): (0.0, -8.0, 0.0),
}


def _nonmanual(desc: SignDescription, keys: list[Key]) -> list[Key]:
    if not desc.nonmanual:
        return keys
    face: dict[str, float] = {}
    head = None
    for nm in desc.nonmanual:
        if (nm.tier, nm.tag) in FACE_TAGS:
            face.update(FACE_TAGS[(nm.tier, nm.tag)])
        elif (nm.tier, nm.tag) in HEAD_TAGS:
            head = np.array(HEAD_TAGS[(nm.tier, nm.tag)])
        else:
            raise UnsupportedSignError(f"non-manual {nm.tier} {nm.tag!r}")
    out = []
    for k, key in enumerate(keys):
        last = k == len(keys) - 1
        h = None
        if head is not None:
            h = (0.0, 0.0, 0.0) if k == 0 or last else tuple(float(v) for v in head * (1 if k % 2 else -1))
        out.append(replace(key, face={} if last else (face if k == 0 else None), head=h))
    return out


def _needed(a: np.ndarray, b: np.ndarray, via: tuple = ()) -> float:
    """Seconds a minimum-jerk movement from a to b (cm, through via) needs to stay under MAX_SPEED."""
    pts = np.array([a, *via, b], float) / 100.0
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    if len(pts) > 2:
        length *= 1.15  # the spline through the points is longer than the polygon's chords
    return MIN_JERK_PEAK * length / MAX_SPEED


def _timed_keys(events: list[tuple[float, State | None, State | None, bool]]) -> list[Key]:
    """Keys from (gap, dom, ndom, travel) events; a gap grows where the hands would move too fast.
    A travelling key (the preparation, the way to the next part of a compound) passes in front of
    the body."""
    keys: list[Key] = []
    pos = {"dom": REST_CM, "ndom": REST_CM * MIRROR}
    t = 0.0
    for gap, dom, ndom, travel in events:
        hands = {
            "dom": _hand(dom) if dom is not None else None,
            "ndom": _hand(ndom) if ndom is not None else None,
        }
        need = 0.0
        for role, h in hands.items():
            if h is None:
                continue
            if travel:
                hands[role] = h = replace(h, via=(_clear_point(pos[role], np.array(h.pos)),))
            need = max(need, _needed(pos[role], np.array(h.pos), h.via))
            pos[role] = np.array(h.pos)
        t += max(gap, need)
        if keys and t - keys[-1].t < 0.034:  # closer than a frame at 30 fps: one key
            prev = keys[-1]
            keys[-1] = Key(prev.t, dom=hands["dom"] or prev.dom, ndom=hands["ndom"] or prev.ndom)
            continue
        keys.append(Key(t, dom=hands["dom"], ndom=hands["ndom"]))
    return keys


def _at(track: list[Seg], times: np.ndarray, tt: float) -> State | None:
    hit = np.flatnonzero(np.abs(times - tt) < 1e-4)
    return track[int(hit[0])].state if len(hit) else None
