"""Read SiGML: `<hns_sign>` (HamNoSys symbols as elements) and `<hamgestural_sign>` (gestural SiGML).

    read_sigml(text) -> list[SiGMLSign]     # gloss, the sign description, its HamNoSys text

Both forms become HamNoSys symbol names and go through the one HamNoSys parser (parser.py):
`<hamnosys_manual>` lists the symbols in order; a gestural sign's elements map onto them (handconfig
handshape/thumbpos/bend/extfidir/palmor, location_bodyarm / location_hand with side and contact,
directedmotion, circularmotion, wristmotion, fingerplay, changeposture, par_motion, seq_motion,
split_motion, rpt_motion, tgt_motion; sign_manual's both_hands / lr_symm / outofphase; a
split_handconfig or split_location for two hands). Non-manual elements (`hamnosys_nonmanual`,
`sign_nonmanual`: head, eyebrows, eye gaze, mouth) become NonManual(tier, tag).

Malformed input raises SiGMLError naming the line and the element or attribute.
"""

from __future__ import annotations

import xml.parsers.expat
from dataclasses import dataclass, field, replace

from .model import NonManual, SignDescription
from .parser import HamNoSysError, parse_hamnosys
from .symbols import SYMBOLS, symbol_named, to_text


class SiGMLError(ValueError):
    """Malformed SiGML: the message names the line and the element or attribute."""


@dataclass
class _Element:
    tag: str
    attrs: dict[str, str]
    line: int
    children: list[_Element] = field(default_factory=list)


@dataclass(frozen=True)
class SiGMLSign:
    gloss: str
    description: SignDescription
    hamnosys: str


def _tree(text: str) -> _Element:
    root = _Element("#document", {}, 0)
    stack = [root]
    p = xml.parsers.expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        el = _Element(tag, dict(attrs), p.CurrentLineNumber)
        stack[-1].children.append(el)
        stack.append(el)

    def end(tag: str) -> None:
        stack.pop()

    p.StartElementHandler = start
    p.EndElementHandler = end
    try:
        p.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise SiGMLError(
            f"SiGML line {exc.lineno}, column {exc.offset + 1}: not well-formed XML "
            f"({xml.parsers.expat.ErrorString(exc.code)})"
        ) from None
    return root


def _where(el: _Element) -> str:
    return f"SiGML line {el.line} <{el.tag}>"


# -- hns_sign ----------------------------------------------------------------------------------------
def _hns_names(manual: _Element) -> list[str]:
    names = []
    for el in manual.children:
        if symbol_named(el.tag) is None:
            raise SiGMLError(f"{_where(el)}: not a HamNoSys symbol")
        names.append(el.tag)
    return names


# -- gestural SiGML ------------------------------------------------------------------------------------
# gestural SiGML's handshape names: the HamNoSys base forms, "flat" for hamflathand
_HANDSHAPES = {("flat" if s.short == "flathand" else s.short) for s in SYMBOLS if s.category == "handshape"}
_THUMB = {
    "out": "hamthumboutmod",
    "across": "hamthumbacrossmod",
    "opposed": "hamthumbopenmod",
    "open": "hamthumbopenmod",
}
_BEND = {
    "straight": "hamfingerstraightmod",
    "bent": "hamfingerbendmod",
    "round": "hamfingerbendmod",
    "hooked": "hamfingerhookmod",
    "dblbent": "hamdoublebent",
    "dblhooked": "hamdoublehooked",
}
_SIDE = {
    "right_at": "hamlrat",
    "left_at": "hamlrat",
    "right_beside": "hamlrbeside",
    "left_beside": "hamlrbeside",
    "dominant_side": "hamlrat",
    "nondominant_side": "hamlrbeside",
}
_REPEAT = {
    "fromstart": "hamrepeatfromstart",
    "fromstart_several": "hamrepeatfromstartseveral",
    "continue": "hamrepeatcontinue",
    "continue_several": "hamrepeatcontinueseveral",
    "reverse": "hamrepeatreverse",
    "swap": "hamrepeatreverse",
}


def _sym(el: _Element, name: str, what: str) -> str:
    if symbol_named(name) is None:
        raise SiGMLError(f"{_where(el)}: unknown {what} {name[3:]!r}")
    return name


def _attr_syms(el: _Element, attr: str, prefix: str, what: str) -> list[str]:
    v = el.attrs.get(attr)
    return [] if v is None else [_sym(el, prefix + v, what)]


def _handconfig(el: _Element) -> list[str]:
    out = []
    hs = el.attrs.get("handshape")
    if hs is not None:
        if hs not in _HANDSHAPES:
            raise SiGMLError(f"{_where(el)}: unknown handshape {hs!r}")
        out.append("hamflathand" if hs == "flat" else "ham" + hs)
        if "thumbpos" in el.attrs:
            t = el.attrs["thumbpos"]
            if t not in _THUMB:
                raise SiGMLError(f"{_where(el)}: unknown thumbpos {t!r}")
            out.append(_THUMB[t])
        if "mainbend" in el.attrs or "bend" in el.attrs:
            b = el.attrs.get("mainbend", el.attrs.get("bend"))
            if b not in _BEND:
                raise SiGMLError(f"{_where(el)}: unknown finger bending {b!r}")
            out.append(_BEND[b])
    out += _attr_syms(el, "extfidir", "hamextfinger", "extended finger direction")
    out += _attr_syms(el, "palmor", "hampalm", "palm orientation")
    return out


def _location(el: _Element) -> list[str]:
    out = []
    side = el.attrs.get("side")
    loc = el.attrs.get("location")
    if loc is not None:
        out.append(_sym(el, "ham" + loc, "location"))
    if side is not None:
        if side not in _SIDE:
            raise SiGMLError(f"{_where(el)}: unknown side {side!r}")
        out.append(_SIDE[side])
    contact = el.attrs.get("contact")
    if contact is not None:
        out.append(_sym(el, "ham" + contact, "contact"))
    return out


def _motion_mods(el: _Element) -> list[str]:
    out = []
    size = el.attrs.get("size")
    if size in ("small", "big", "large"):
        out.append("hamsmallmod" if size == "small" else "hamlargemod")
    elif size is not None:
        raise SiGMLError(f"{_where(el)}: unknown size {size!r}")
    for attr in ("curve",):
        if attr in el.attrs:
            out.append(_sym(el, "hamarc" + el.attrs[attr], "curve"))
    if "zigzag_style" in el.attrs:
        out.append("hamwavy" if el.attrs["zigzag_style"] == "wavy" else "hamzigzag")
    for manner in ("fast", "slow", "tense", "halt"):
        if el.attrs.get("manner") == manner:
            out.append("ham" + manner)
    if "repetition" in el.attrs:
        rep = el.attrs["repetition"]
        if rep not in _REPEAT:
            raise SiGMLError(f"{_where(el)}: unknown repetition {rep!r}")
        out.append(_REPEAT[rep])
    return out


def _gestural(el: _Element) -> list[str]:
    """HamNoSys symbol names for one gestural element (recursively)."""
    t = el.tag
    if t in ("sign_manual", "hamgestural_sign"):
        out = []
        if el.attrs.get("lr_symm") == "true":
            out.append("hamsymmlr")
        elif el.attrs.get("both_hands") == "true" and el.attrs.get("symm", "") == "par":
            out.append("hamsymmpar")
        if el.attrs.get("outofphase") == "true":
            out.append("hamalternatingmotion")
        for c in el.children:
            if c.tag != "sign_nonmanual":
                out += _gestural(c)
        return out
    if t == "handconfig":
        return _handconfig(el)
    if t in ("split_handconfig", "split_location", "split_motion"):
        if len(el.children) != 2:
            raise SiGMLError(f"{_where(el)}: needs two children (dominant, non-dominant)")
        return ["hamparbegin", *_gestural(el.children[0]), "hamplus", *_gestural(el.children[1]), "hamparend"]
    if t in ("location_bodyarm", "location_hand"):
        return _location(el)
    if t == "directedmotion":
        d = el.attrs.get("direction")
        if d is None:
            raise SiGMLError(f"{_where(el)}: needs a direction")
        return [_sym(el, "hammove" + d, "direction"), *_motion_mods(el)]
    if t == "circularmotion":
        a = el.attrs.get("axis")
        if a is None:
            raise SiGMLError(f"{_where(el)}: needs an axis")
        return [_sym(el, "hamcircle" + a, "circle axis"), *_motion_mods(el)]
    if t == "wristmotion":
        return [_sym(el, "ham" + el.attrs.get("motion", ""), "wrist motion"), *_motion_mods(el)]
    if t == "fingerplay":
        return ["hamfingerplay", *_motion_mods(el)]
    if t == "nomotion":
        return ["hamnomotion"]
    if t == "changeposture":
        return ["hamreplace", *[s for c in el.children for s in _gestural(c)]]
    if t in ("par_motion", "seq_motion", "tgt_motion"):
        inner = [s for c in el.children for s in _gestural(c)]
        if t == "tgt_motion":
            return inner
        kind = "par" if t == "par_motion" else "seq"
        return [f"ham{kind}begin", *inner, f"ham{kind}end"]
    if t == "rpt_motion":
        inner = [s for c in el.children for s in _gestural(c)]
        return [*inner, *_motion_mods(el)]
    raise SiGMLError(f"{_where(el)}: element not supported in gestural SiGML")


_NONMANUAL = {
    "hnm_head": "head",
    "hnm_eyebrows": "eyebrows",
    "hnm_eyegaze": "eyegaze",
    "hnm_mouthpicture": "mouthpicture",
    "hnm_mouthgesture": "mouthgesture",
    "hnm_body": "body",
    "hnm_shoulder": "shoulder",
    "hnm_eyelids": "eyelids",
    "hnm_nose": "nose",
    "hnm_extra": "extra",
    "head_tier": "head",
    "eyebrows_tier": "eyebrows",
    "mouthing_tier": "mouthpicture",
}


def _nonmanuals(el: _Element) -> list[NonManual]:
    out = []
    for c in el.children:
        if c.tag in _NONMANUAL:
            tag = c.attrs.get("tag") or c.attrs.get("picture") or c.attrs.get("movement") or ""
            out.append(NonManual(_NONMANUAL[c.tag], tag))
        out += _nonmanuals(c)
    return out


def _child(el: _Element, tag: str) -> _Element | None:
    return next((c for c in el.children if c.tag == tag), None)


def read_sigml(text: str) -> list[SiGMLSign]:
    """Every sign of a SiGML document; SiGMLError (line, element) when malformed."""
    root = _tree(text)
    top = root.children[0] if root.children else None
    if top is None or top.tag != "sigml":
        raise SiGMLError("SiGML: the document element must be <sigml>")
    out = []
    for k, el in enumerate(top.children, 1):
        gloss = el.attrs.get("gloss") or f"sign{k}"
        if el.tag == "hns_sign":
            manual = _child(el, "hamnosys_manual")
            if manual is None:
                raise SiGMLError(f"{_where(el)}: has no <hamnosys_manual>")
            names = _hns_names(manual)
            non = _nonmanuals(_child(el, "hamnosys_nonmanual") or _Element("", {}, 0))
        elif el.tag == "hamgestural_sign":
            manual = _child(el, "sign_manual")
            if manual is None:
                raise SiGMLError(f"{_where(el)}: has no <sign_manual>")
            names = _gestural(manual)
            non = _nonmanuals(_child(el, "sign_nonmanual") or _Element("", {}, 0))
        else:
            raise SiGMLError(f"{_where(el)}: expected <hns_sign> or <hamgestural_sign>")
        if not names:
            raise SiGMLError(f"{_where(el)}: the sign has no manual part")
        ham = to_text(names)
        try:
            desc = parse_hamnosys(ham, gloss=gloss)
        except HamNoSysError as exc:
            pos = exc.position
            what = (
                f" (symbol {pos + 1} of the manual part: {names[pos]})"
                if pos is not None and pos < len(names)
                else ""
            )
            raise SiGMLError(f"{_where(el)} gloss {gloss!r}: {exc}{what}") from None
        out.append(SiGMLSign(gloss, replace(desc, nonmanual=tuple(non)), ham))
    if not out:
        raise SiGMLError("SiGML: no <hns_sign> or <hamgestural_sign> in the document")
    return out
