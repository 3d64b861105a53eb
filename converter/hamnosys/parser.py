"""Read HamNoSys 4 text (Unicode private-use code points) into a typed sign description.

    parse_hamnosys(text) -> SignDescription
    tokenize(text) -> list[Token]

Malformed input (a character that is no HamNoSys symbol, unbalanced brackets, no handshape) raises
HamNoSysError naming the position and the symbol. Symbols that are valid HamNoSys but that this reader
does not interpret where they stand are not guessed at: each becomes a Problem (name, position, why)
in `SignDescription.problems`, and the sign is not `complete`.

The grammar followed (HamNoSys 4, as the DGS transcriptions use it):

    sign     := [symmetry [modifiers]] config [location] action* [plus sign]   (top-level plus: compound)
    config   := handshape orientation | par(handshape orientation plus handshape orientation)
                | handshape par(orientation plus orientation)
    location := [par(site plus site)] [contact] [site-phrase] [seq(contact sites)]
    action   := movement [modifiers] [target location] | replace config-part | par(...) | seq(...)
                | fusion(...) | repeat | par(action plus action)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .model import (
    Action,
    FingerSpec,
    HandConfig,
    Handshape,
    HandSite,
    Location,
    Movement,
    Orientation,
    Problem,
    SignDescription,
)
from .symbols import Symbol, symbol_for_char

FINGER_DIGIT = {"hamthumb": 1, "hamindexfinger": 2, "hammiddlefinger": 3, "hamringfinger": 4, "hampinky": 5}
BEND_WORD = {
    "hamfingerstraightmod": "straight",
    "hamfingerbendmod": "bent",
    "hamfingerhookmod": "hooked",
    "hamdoublebent": "doublebent",
    "hamdoublehooked": "doublehooked",
}
THUMB_WORD = {"hamthumboutmod": "out", "hamthumbacrossmod": "across", "hamthumbopenmod": "open"}
SITE_CATEGORIES = ("body", "arm", "neutral", "handpart", "finger", "fingerpart", "side")
MOVEMENT_STARTS = ("move", "circle", "wrist", "nomotion", "replace", "movecross")


class HamNoSysError(ValueError):
    """Malformed HamNoSys: the message names the position and the symbol."""

    def __init__(self, message: str, position: int | None = None, symbol: str | None = None) -> None:
        where = f" at position {position}" if position is not None else ""
        what = f" ({symbol})" if symbol else ""
        super().__init__(f"HamNoSys{where}{what}: {message}")
        self.position = position
        self.symbol = symbol


@dataclass(frozen=True)
class Token:
    symbol: Symbol
    pos: int

    @property
    def name(self) -> str:
        return self.symbol.name

    @property
    def cat(self) -> str:
        return self.symbol.category


@dataclass
class Group:
    """A bracket group: kind seq / par / fusion; `parts` split at top-level hamplus."""

    kind: str
    pos: int
    parts: list[list[Token | Group]] = field(default_factory=lambda: [[]])

    @property
    def split(self) -> bool:
        return len(self.parts) > 1

    @property
    def items(self) -> list[Token | Group]:
        return [x for p in self.parts for x in p]


Node = Token | Group


def tokenize(text: str) -> list[Token]:
    """The symbols of a HamNoSys text; HamNoSysError at the first character that is not one."""
    out = []
    for pos, ch in enumerate(text):
        if ch in "\t\n\r ":
            continue  # layout between symbols
        sym = symbol_for_char(ch)
        if sym is None:
            raise HamNoSysError(f"{ch!r} (U+{ord(ch):04X}) is not a HamNoSys symbol", pos, f"U+{ord(ch):04X}")
        out.append(Token(sym, pos))
    return out


def group(tokens: list[Token]) -> list[Node]:
    """Nest the bracket groups; HamNoSysError for unbalanced or mismatched brackets."""
    root = Group("root", -1)
    stack = [root]
    for t in tokens:
        if t.cat == "open":
            g = Group(t.name[3:-5], t.pos)
            stack[-1].parts[-1].append(g)
            stack.append(g)
        elif t.cat == "close":
            kind = t.name[3:-3]
            if len(stack) == 1:
                raise HamNoSysError("closing bracket without an opening one", t.pos, t.name)
            if stack[-1].kind != kind:
                raise HamNoSysError(
                    f"closes a {kind} group, but the open one is {stack[-1].kind} "
                    f"(opened at position {stack[-1].pos})",
                    t.pos,
                    t.name,
                )
            stack.pop()
        elif t.cat == "plus" and len(stack) > 1 and stack[-1].kind == "par":
            stack[-1].parts.append([])
        else:
            stack[-1].parts[-1].append(t)
    if len(stack) > 1:
        g = stack[-1]
        raise HamNoSysError(f"the {g.kind} group opened here is never closed", g.pos, f"ham{g.kind}begin")
    return root.parts[0]


def _is(node: Node | None, *cats: str) -> bool:
    return isinstance(node, Token) and node.cat in cats


def _first_token(nodes: list[Node]) -> Token | None:
    for n in nodes:
        if isinstance(n, Token):
            return n
        t = _first_token(n.items)
        if t is not None:
            return t
    return None


class _Reader:
    """A cursor over one level of nodes; collects Problems instead of guessing."""

    def __init__(self, nodes: list[Node], problems: list[Problem]) -> None:
        self.nodes = nodes
        self.i = 0
        self.problems = problems

    def peek(self, k: int = 0) -> Node | None:
        j = self.i + k
        return self.nodes[j] if j < len(self.nodes) else None

    def take(self) -> Node:
        n = self.nodes[self.i]
        self.i += 1
        return n

    def done(self) -> bool:
        return self.i >= len(self.nodes)

    def problem(self, node: Node, message: str) -> None:
        tok = node if isinstance(node, Token) else _first_token([node])
        if isinstance(node, Group):
            self.problems.append(Problem(node.pos, f"ham{node.kind}begin", message))
        elif tok is not None:
            self.problems.append(Problem(tok.pos, tok.name, message))


# -- handshape and orientation ---------------------------------------------------------------------
def _handshape(r: _Reader) -> Handshape:
    base = r.take()
    assert isinstance(base, Token) and base.cat == "handshape"
    thumb = bend = None
    fingers: list[FingerSpec] = []
    pending: list[int] = []
    between = None
    while not r.done():
        n = r.peek()
        if _is(n, "thumb") and not pending:
            thumb = THUMB_WORD[r.take().name]
        elif _is(n, "finger"):
            pending.append(FINGER_DIGIT[r.take().name])
        elif _is(n, "bend"):
            word = BEND_WORD[r.take().name]
            if pending:
                fingers.append(FingerSpec(tuple(pending), word))
                pending = []
            elif bend is None:
                bend = word
            else:
                r.problem(n, "a second finger bending for the same fingers")
        elif _is(n, "thumb") and pending:
            fingers.append(FingerSpec(tuple(pending)))
            pending = []
        elif _is(n, "between") and _is(r.peek(1), "handshape"):
            r.take()
            between = _handshape(r)
            break
        elif _is(n, "fingerpart"):
            r.problem(r.take(), "a finger contact detail inside a handshape is not supported")
        else:
            break
    if pending:
        fingers.append(FingerSpec(tuple(pending)))
    return Handshape(base.name[3:], thumb, bend, tuple(fingers), between)


def _direction_pair(r: _Reader, cat: str) -> tuple[str, str | None]:
    """One direction symbol of `cat`, optionally followed by (between) a second one."""
    first = r.take()
    prefix = "hamextfinger" if cat == "extfinger" else "hampalm"
    d1 = first.name[len(prefix) :]
    if _is(r.peek(), "between") and _is(r.peek(1), cat):
        r.take()
        return d1, r.take().name[len(prefix) :]
    if _is(r.peek(), cat):  # two symbols in a row: the direction half way between them
        return d1, r.take().name[len(prefix) :]
    return d1, None


def _orientation(r: _Reader, change: bool = False) -> Orientation | None:
    """extfinger [palm]; in a change either may be given alone (the other is kept)."""
    ext = ext2 = None
    if _is(r.peek(), "extfinger"):
        ext, ext2 = _direction_pair(r, "extfinger")
    elif not (change and _is(r.peek(), "palm")):
        return None
    if _is(r.peek(), "orirelative"):
        r.problem(r.take(), "relative orientation (hamorirelative) is not supported")
    if not _is(r.peek(), "palm"):
        if not change:
            node = r.peek() or r.nodes[r.i - 1]
            r.problem(node, "expected a palm orientation after the extended finger direction")
        return Orientation(ext or "", "", ext2, None)
    palm, palm2 = _direction_pair(r, "palm")
    if _is(r.peek(), "orirelative"):
        r.problem(r.take(), "relative orientation (hamorirelative) is not supported")
    return Orientation(ext or "", palm, ext2, palm2)


def _sub(nodes: list[Node], r: _Reader) -> _Reader:
    return _Reader(nodes, r.problems)


def _rest_problems(r: _Reader, why: str) -> None:
    while not r.done():
        r.problem(r.take(), why)


def _config(r: _Reader) -> HandConfig:
    hs = _handshape(r)
    ori = _orientation(r)
    return HandConfig(hs, ori)


# -- locations ---------------------------------------------------------------------------------------
def _hand_site(r: _Reader) -> HandSite | None:
    fingers: list[int] = []
    part = face = None
    while not r.done():
        n = r.peek()
        if _is(n, "handpart") and part is not None and face is None and part.startswith("finger"):
            face = r.take().name[3:]  # "fingermidjoint handback": that side of the finger part
        elif _is(n, "finger"):
            fingers.append(FINGER_DIGIT[r.take().name])
        elif _is(n, "between") and _is(r.peek(1), "finger") and fingers and part is None:
            r.take()  # "thumb between index ...": the fingers named all take part
        elif _is(n, "fingerpart", "handpart") and part is None:
            part = r.take().name[3:]
        elif _is(n, "between") and _is(r.peek(1), "finger", "fingerpart", "handpart") and (part or fingers):
            r.take()
            other = _hand_site(r)
            return HandSite(part, tuple(fingers), other, face)
        else:
            break
    if not fingers and part is None:
        return None
    return HandSite(part, tuple(fingers), None, face)


def _site(r: _Reader) -> Location | None:
    """One place: body/arm/neutral site or a hand site, with left/right modifiers around it."""
    side = None
    while _is(r.peek(), "side"):
        side = "at" if r.take().name == "hamlrat" else "beside"
    n = r.peek()
    if _is(n, "body", "arm", "neutral"):
        site = r.take().name[3:]
        while _is(r.peek(), "side"):
            side = "at" if r.take().name == "hamlrat" else "beside"
        return Location(site=site, side=side)
    hand = _hand_site(r)
    if hand is None:
        if side is not None:
            return Location(site=None, side=side)
        return None
    while _is(r.peek(), "side"):
        side = "at" if r.take().name == "hamlrat" else "beside"
    return Location(site=None, side=side, hand=hand)


def _contact_bracket(g: Group, r: _Reader, loc: Location) -> Location:
    """seq(contact sites...): how the contact is made: the moving hand's part, the place touched."""
    sub = _sub(g.items, r)
    contact = sub.take().name[3:]
    own = loc.own
    place = loc
    while not sub.done():
        s = _site(sub)
        if s is None:
            n = sub.take()
            if _is(n, "contact"):
                if contact == "brushing" and n.name in ("hamtouch", "hamclose"):
                    continue  # brushing then touching / close: the brushing contact says it
                sub.problem(n, "a second contact in one contact bracket")
            else:
                sub.problem(n, "not a place in a contact bracket")
            continue
        if s.hand is not None and own is None and s.site is None:
            own = s.hand
        elif s.hand is not None:
            place = replace(place, site=None, hand=s.hand, side=s.side or place.side)
        else:
            place = replace(place, site=s.site, hand=None, side=s.side or place.side)
    return replace(place, contact=contact, own=own)


def _location_phrase(r: _Reader) -> Location | None:
    """site [between site] [contact] [seq(contact ...)]"""
    start = r.i
    contact = None
    if _is(r.peek(), "contact") and _starts_site(r.peek(1)):
        contact = r.take().name[3:]
    loc = _site(r)
    if loc is None:
        r.i = start
        return None
    if _is(r.peek(), "between"):
        r.take()
        second = _site(r)
        if second is None:
            r.problem(r.nodes[r.i - 1], "between without a second place")
        else:
            loc = replace(loc, between=second)
    if _is(r.peek(), "contact"):
        contact = r.take().name[3:]
    loc = replace(loc, contact=contact)
    nxt = r.peek()
    if isinstance(nxt, Group) and nxt.kind == "seq" and nxt.items and _is(nxt.items[0], "contact"):
        r.take()
        loc = _contact_bracket(nxt, r, loc)
    return loc


def _starts_site(n: Node | None) -> bool:
    return _is(n, *SITE_CATEGORIES)


def _is_hand_only(loc: Location | None) -> bool:
    return loc is not None and loc.site is None and loc.hand is not None


# -- actions -------------------------------------------------------------------------------------------
def _movement(r: _Reader) -> Movement:
    head = r.take()
    kind = {
        "move": "straight",
        "circle": "circle",
        "nomotion": "hold",
        "replace": "change",
        "movecross": "cross",
    }.get(head.cat, head.cat)
    direction = motion = None
    change = None
    if head.cat == "move":
        direction = head.name[7:]
    elif head.cat == "circle":
        direction = head.name[9:]
    elif head.cat == "wrist":
        motion = head.name[3:]
        kind = "fingerplay" if motion == "fingerplay" else "wrist"
    elif head.cat == "movecross":
        r.problem(head, "cross movements are not supported")
    elif head.cat == "replace":
        change, other = _change(r)
        if change is None:
            r.problem(head, "replace without a new handshape or orientation")
        m = Movement(kind, change=change, change_other=other, positions=(head.pos,))
        return _modifiers(r, m)
    m = Movement(kind, direction=direction, motion=motion, change=change, positions=(head.pos,))
    if kind == "straight" and _is(r.peek(), "between") and _is(r.peek(1), "move"):
        r.take()
        m = replace(m, direction_between=r.take().name[7:])
    return _modifiers(r, m)


def _change_part(r: _Reader) -> HandConfig | None:
    hs = _handshape(r) if _is(r.peek(), "handshape") else None
    ori = _orientation(r, change=True)
    return None if hs is None and ori is None else HandConfig(hs, ori)


def _change(r: _Reader) -> tuple[HandConfig | None, HandConfig | None]:
    """What replace changes to: one configuration, or par(dominant plus non-dominant)."""
    n = r.peek()
    if isinstance(n, Group) and n.kind == "par" and n.split:
        first = _first_token(n.parts[0])
        if _is(first, "handshape", "extfinger", "palm"):
            r.take()
            parts = []
            for p in n.parts[:2]:
                sub = _sub(p, r)
                parts.append(_change_part(sub))
                _rest_problems(sub, "not understood in a change")
            return parts[0], parts[1]
    return _change_part(r), None


def _modifiers(r: _Reader, m: Movement) -> Movement:
    manner: list[str] = list(m.manner)
    clock: list[str] = list(m.clock)
    while not r.done():
        n = r.peek()
        if _is(n, "size"):
            m = replace(m, size="small" if r.take().name == "hamsmallmod" else "large")
        elif _is(n, "arc") and m.kind == "straight":
            m = replace(m, arc=r.take().name[6:])
        elif _is(n, "wave") and m.kind == "straight":
            m = replace(m, path=r.take().name[3:])
        elif _is(n, "ellipse") and (m.kind == "circle" or m.path):
            m = replace(m, ellipse=r.take().name[10:])
        elif _is(n, "clock") and m.kind == "circle":
            clock.append(r.take().name[8:])
        elif _is(n, "manner"):
            manner.append(r.take().name[3:])
        elif _is(n, "grow"):
            m = replace(m, grow=r.take().name[3:])
        elif _is(n, "bend") and m.kind == "change" and m.change and m.change.handshape is None:
            r.problem(r.take(), "a finger bending without a handshape in a change")
        else:
            break
    return replace(m, manner=tuple(manner), clock=tuple(clock))


def _target(r: _Reader, m: Movement) -> Movement:
    """A location right after a movement is where it goes; a bare contact: it ends touching."""
    if _is(r.peek(), "contact") and not _starts_site(r.peek(1)):
        return replace(m, target=Location(contact=r.take().name[3:]))
    loc = _location_phrase(r)
    return m if loc is None else replace(m, target=loc)


def _actions(r: _Reader, two_handed: bool) -> list[Action]:
    out: list[Action] = []
    since_repeat = 0
    while not r.done():
        n = r.peek()
        if _is(n, *MOVEMENT_STARTS):
            m = _target(r, _movement(r))
            out.append(Action("move", movement=m))
        elif _is(n, "repeat"):
            reps = []
            while _is(r.peek(), "repeat"):
                reps.append(r.take().name[9:])
            body = out[since_repeat:] or out[-1:]
            if not body:
                r.problem(n, "a repetition with no movement before it")
                continue
            keep = out[: len(out) - len(body)]
            act = body[0] if len(body) == 1 else Action("seq", tuple(body))
            out = keep + [replace(act, repeat=act.repeat + tuple(reps))]
            since_repeat = len(out)
        elif _is(n, "alternating"):
            r.take()
            if out:
                out[-1] = replace(out[-1], alternating=True)
            else:
                r.problem(n, "alternating with no movement before it")
        elif _is(n, "contact") and not _starts_site(r.peek(1)) and out and out[-1].kind == "move":
            last = out[-1].movement
            out[-1] = replace(out[-1], movement=replace(last, target=Location(contact=r.take().name[3:])))
        elif _starts_site(n) or _is(n, "contact"):
            loc = _location_phrase(r)
            if loc is None:
                r.problem(r.take(), "not understood here (expected a movement)")
                continue
            if out and out[-1].kind == "move" and out[-1].movement.target is None:
                out[-1] = replace(out[-1], movement=replace(out[-1].movement, target=loc))
            else:
                out.append(Action("move", movement=Movement("target", target=loc)))
        elif isinstance(n, Group):
            r.take()
            act = _group_action(n, r, two_handed)
            if act is not None:
                out.append(act)
        else:
            r.problem(r.take(), "not understood here (expected a movement)")
    return out


def _relation(g: Group, r: _Reader) -> Location | None:
    """par(hand site plus hand site): the dominant hand's part at the other hand's part, or None."""
    if not (g.kind == "par" and len(g.parts) == 2):
        return None
    sites = []
    for p in g.parts:
        probe = _Reader(p, [])
        s = _hand_site(probe)
        if s is None or not probe.done():
            return None
        sites.append(s)
    return Location(hand=sites[1], own=sites[0])


def _group_action(g: Group, r: _Reader, two_handed: bool) -> Action | None:
    rel = _relation(g, r)
    if rel is not None:
        if _is(r.peek(), "contact"):
            rel = replace(rel, contact=r.take().name[3:])
        loc = _location_phrase(r)
        if loc is not None and loc.hand is None:
            rel = replace(rel, between=loc)  # the pair is taken there
        return Action("move", movement=Movement("target", target=rel))
    if g.kind == "par" and g.split:
        if len(g.parts) > 2:
            r.problem(g, "more than two parts in a two-handed group")
        sides = []
        for part in g.parts[:2]:
            acts = _actions(_sub(part, r), two_handed)
            sides.append(Action("seq", tuple(acts)) if len(acts) != 1 else acts[0])
        return Action("split", tuple(sides))
    items = g.items
    if g.kind == "seq" and items and _is(items[0], "repeat"):
        # seq(repeat movement): repeat what came before, each time displaced by the movement
        sub = _sub(items, r)
        reps = []
        while _is(sub.peek(), "repeat"):
            reps.append(sub.take().name[9:])
        shift = _actions(sub, two_handed)
        return Action("shift", tuple(shift), repeat=tuple(reps))
    if g.kind == "seq" and items and _is(items[0], "contact"):
        loc = _contact_bracket(g, r, Location())
        return Action("move", movement=Movement("target", target=loc))
    acts = _actions(_sub(items, r), two_handed)
    if not acts:
        return None
    if len(acts) == 1 and g.kind != "fusion":
        return acts[0]
    return Action({"par": "par", "seq": "seq", "fusion": "fusion"}[g.kind], tuple(acts))


# -- the sign -------------------------------------------------------------------------------------------
def _initial(r: _Reader, desc: dict) -> None:
    """Hand configuration(s), then the location block."""
    n = r.peek()
    if _is(n, "handshape"):
        hs = _handshape(r)
        nxt = r.peek()
        shared = None
        if _is(nxt, "extfinger") and isinstance(r.peek(1), Group):
            shared, _ = _direction_pair(r, "extfinger")  # one finger direction, the palms differ
            nxt = r.peek()
        if (
            isinstance(nxt, Group)
            and nxt.kind == "par"
            and nxt.split
            and _is(_first_token(nxt.parts[0]), "extfinger", "palm")
        ):
            r.take()
            oris = []
            for p in nxt.parts[:2]:
                sub = _sub(p, r)
                o = _orientation(sub, change=shared is not None)
                if o is not None and shared is not None and not o.extfinger:
                    o = replace(o, extfinger=shared)
                oris.append(o)
                _rest_problems(sub, "not understood in an orientation")
            desc["dominant"] = HandConfig(hs, oris[0])
            desc["nondominant"] = HandConfig(hs, oris[1])
        else:
            desc["dominant"] = HandConfig(hs, _orientation(r))
    elif (
        isinstance(n, Group)
        and n.kind == "par"
        and n.split
        and all(_is(p[0] if p else None, "handshape") for p in n.parts)
        and all(not any(_is(x, "extfinger") for x in p) for p in n.parts)
        and _is(r.peek(1), "extfinger")
    ):
        r.take()  # par(handshape plus handshape) orientation: the orientation is shared
        shapes = []
        for part in n.parts[:2]:
            sub = _sub(part, r)
            shapes.append(_handshape(sub))
            _rest_problems(sub, "not understood in a handshape")
        ori = _orientation(r)
        desc["dominant"], desc["nondominant"] = HandConfig(shapes[0], ori), HandConfig(shapes[1], ori)
    elif isinstance(n, Group) and n.kind == "par" and n.split and _is(_first_token(n.parts[0]), "handshape"):
        r.take()
        configs = []
        for part in n.parts[:2]:
            sub = _sub(part, r)
            if _is(sub.peek(), "nondominant"):
                sub.problem(sub.take(), "a non-dominant hand copied from the dominant one is not supported")
                if _is(sub.peek(), "etc"):
                    sub.take()
                configs.append(HandConfig(None, _orientation(sub)))
            elif _is(sub.peek(), "handshape"):
                configs.append(_config(sub))
            else:
                configs.append(HandConfig())
            _rest_problems(sub, "not understood in a hand configuration")
        desc["dominant"], desc["nondominant"] = configs[0], configs[1]
    else:
        node = n if n is not None else None
        raise HamNoSysError(
            "a sign must start with a handshape (after an optional symmetry)",
            node.pos if isinstance(node, Token) else getattr(node, "pos", None),
            node.name if isinstance(node, Token) else None,
        )
    _location_block(r, desc)


def _location_block(r: _Reader, desc: dict) -> None:
    two = desc.get("symmetry") is not None or desc.get("nondominant") is not None
    n = r.peek()
    relation = None
    if isinstance(n, Group) and n.kind == "par" and n.split:
        parts = [_location_phrase(_sub(p, r)) for p in n.parts[:2]]
        subs_ok = all(p is not None for p in parts)
        if subs_ok and all(_is_hand_only(p) and p.between is None for p in parts):
            r.take()
            relation = Location(
                hand=parts[1].hand, own=parts[0].hand, contact=parts[0].contact or parts[1].contact
            )
        elif subs_ok:
            r.take()
            # re-read with problems recorded this time
            subs = [_sub(p, r) for p in n.parts[:2]]
            locs = []
            for s in subs:
                locs.append(_location_phrase(s))
                _rest_problems(s, "not understood in a location")
            desc["location"], desc["nondominant_location"] = locs
            if _is(r.peek(), "contact"):
                desc["location"] = replace(locs[0], contact=r.take().name[3:])
            return
    if two and relation is None and _is(r.peek(), "contact"):
        relation = Location(contact=r.take().name[3:])  # the hands touch each other
    elif relation is not None and _is(r.peek(), "contact"):
        relation = replace(relation, contact=r.take().name[3:])
    loc = _location_phrase(r)
    if loc is not None and _is_hand_only(loc) and two and relation is None:
        relation, loc = loc, None  # a part of the other hand: the dominant hand is placed there
        relation = Location(
            hand=relation.hand, own=relation.own, contact=relation.contact, side=relation.side
        )
    if relation is not None:
        desc["relation"] = relation
    if loc is not None:
        desc["location"] = loc


def parse_hamnosys(text: str, gloss: str | None = None) -> SignDescription:
    """A sign description of HamNoSys 4 text. HamNoSysError when malformed; see the module doc."""
    if not isinstance(text, str) or not text.strip():
        raise HamNoSysError("empty HamNoSys text")
    nodes = group(tokenize(text))
    problems: list[Problem] = []
    parts = _split_compound(nodes)
    descs = []
    for part in parts:
        descs.append(_sign(part, problems))
    desc = descs[-1]
    for prev in reversed(descs[:-1]):
        desc = replace(prev, continuation=desc)
    return replace(desc, text=text, problems=tuple(sorted(problems, key=lambda p: p.position)), gloss=gloss)


def _split_compound(nodes: list[Node]) -> list[list[Node]]:
    parts: list[list[Node]] = [[]]
    for n in nodes:
        if _is(n, "plus"):
            parts.append([])
        else:
            parts[-1].append(n)
    if any(not p for p in parts[1:]):
        raise HamNoSysError("nothing after a top-level hamplus", None, "hamplus")
    return parts


def _sign(nodes: list[Node], problems: list[Problem]) -> SignDescription:
    r = _Reader(nodes, problems)
    desc: dict = {}
    if _is(r.peek(), "symmetry"):
        desc["symmetry"] = "lr" if r.take().name == "hamsymmlr" else "par"
        mods = []
        while not r.done() and not _is(r.peek(), "handshape") and not isinstance(r.peek(), Group):
            n = r.take()
            if _is(n, "alternating"):
                desc["alternating"] = True
            else:
                mods.append(n.name)
                r.problem(n, "this symmetry modifier is not supported")
        desc["symmetry_modifiers"] = tuple(mods)
    if _is(r.peek(), "nondominant"):
        r.problem(r.take(), "a sign of the non-dominant hand alone is not supported")
    _initial(r, desc)
    two = desc.get("symmetry") is not None or desc.get("nondominant") is not None
    desc["actions"] = tuple(_actions(r, two))
    return SignDescription(text="", **desc)
