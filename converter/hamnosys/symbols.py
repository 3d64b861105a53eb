"""The HamNoSys 4 symbol set: Unicode code point (private use area, as the HamNoSys 4 font and
SiGML define them) <-> SiGML symbol name, with the category the reader parses by.

This table is the one owner of the code points; `tests/test_hamnosys_symbols.py` compares it with the
conversion table of the PyPI package `hamnosys` 0.1.0 when that wheel is at hand.
"""

from __future__ import annotations

from dataclasses import dataclass

# The 18 directions of extended fingers and straight movements, in code point order. Letters: u up,
# d down, l / r the signer's left / right, o out (away from the body), i in (towards the body).
DIRECTIONS_18 = (
    "u",
    "ur",
    "r",
    "dr",
    "d",
    "dl",
    "l",
    "ul",
    "ol",
    "o",
    "or",
    "il",
    "i",
    "ir",
    "ui",
    "di",
    "do",
    "uo",
)
CIRCLE_AXES = (
    "o",
    "i",
    "d",
    "u",
    "l",
    "r",
    "ul",
    "dr",
    "ur",
    "dl",
    "ol",
    "ir",
    "or",
    "il",
    "ui",
    "do",
    "uo",
    "di",
)
PALM_8 = ("u", "ur", "r", "dr", "d", "dl", "l", "ul")
CLOCK = ("u", "ul", "l", "dl", "d", "dr", "r", "ur", "full")


@dataclass(frozen=True)
class Symbol:
    code: int  # Unicode code point
    name: str  # SiGML name, e.g. "hamflathand"
    category: str  # what the reader treats it as (see CATEGORIES)

    @property
    def short(self) -> str:
        """The name without its "ham" prefix, for readable output."""
        return self.name[3:] if self.name.startswith("ham") else self.name


CATEGORIES = {
    "handshape": "base handshape",
    "thumb": "thumb modifier",
    "bend": "finger bending",
    "extfinger": "extended finger direction",
    "palm": "palm orientation",
    "body": "body location",
    "side": "left/right location modifier",
    "coref": "co-reference",
    "neutral": "neutral space",
    "arm": "arm location",
    "handpart": "part of the hand",
    "finger": "finger (digit)",
    "fingerpart": "part of a finger",
    "wristto": "wrist towards",
    "move": "straight movement",
    "circle": "circular movement",
    "wrist": "wrist or finger movement",
    "replace": "change (replace)",
    "movecross": "cross movement",
    "nomotion": "no movement",
    "clock": "clock position",
    "arc": "arc",
    "wave": "wavy or zigzag path",
    "ellipse": "ellipse",
    "grow": "increasing/decreasing",
    "size": "size modifier",
    "manner": "manner",
    "contact": "contact",
    "repeat": "repetition",
    "alternating": "alternating",
    "open": "group open",
    "close": "group close",
    "between": "between",
    "plus": "two-handed separator",
    "symmetry": "symmetry",
    "nondominant": "non-dominant hand",
    "nonipsi": "non-ipsilateral",
    "etc": "et cetera",
    "orirelative": "relative orientation",
    "mime": "mime",
    "version": "version marker",
    "punctuation": "punctuation",
    "alt": "alternative",
}


def _table() -> list[Symbol]:
    out: list[Symbol] = []

    def add(code: int, name: str, cat: str) -> None:
        out.append(Symbol(code, "ham" + name, cat))

    for k, n in enumerate(
        (
            "fist",
            "flathand",
            "finger2",
            "finger23",
            "finger23spread",
            "finger2345",
            "pinch12",
            "pinchall",
            "pinch12open",
            "cee12",
            "ceeall",
            "ceeopen",
        )
    ):
        add(0xE000 + k, n, "handshape")
    for k, n in enumerate(("thumboutmod", "thumbacrossmod", "thumbopenmod")):
        add(0xE00C + k, n, "thumb")
    for k, n in enumerate(
        ("fingerstraightmod", "fingerbendmod", "fingerhookmod", "doublebent", "doublehooked")
    ):
        add(0xE010 + k, n, "bend")
    for k, d in enumerate(DIRECTIONS_18):
        add(0xE020 + k, "extfinger" + d, "extfinger")
    for k, d in enumerate(PALM_8):
        add(0xE038 + k, "palm" + d, "palm")
    for k, n in enumerate(
        (
            "head",
            "headtop",
            "forehead",
            "eyebrows",
            "eyes",
            "nose",
            "nostrils",
            "ear",
            "earlobe",
            "cheek",
            "lips",
            "tongue",
            "teeth",
            "chin",
            "underchin",
            "neck",
            "shouldertop",
            "shoulders",
            "chest",
            "stomach",
            "belowstomach",
        )
    ):
        add(0xE040 + k, n, "body")
    add(0xE058, "lrbeside", "side")
    add(0xE059, "lrat", "side")
    add(0xE05A, "coreftag", "coref")
    add(0xE05B, "corefref", "coref")
    add(0xE05F, "neutralspace", "neutral")
    for k, n in enumerate(("upperarm", "elbow", "elbowinside", "lowerarm")):
        add(0xE060 + k, n, "arm")
    for k, n in enumerate(
        ("wristback", "wristpulse", "thumbball", "palm", "handback", "thumbside", "pinkyside")
    ):
        add(0xE064 + k, n, "handpart")
    for k, n in enumerate(("thumb", "indexfinger", "middlefinger", "ringfinger", "pinky")):
        add(0xE070 + k, n, "finger")
    for k, n in enumerate(
        ("fingertip", "fingernail", "fingerpad", "fingermidjoint", "fingerbase", "fingerside")
    ):
        add(0xE075 + k, n, "fingerpart")
    for k, n in enumerate(("wristtopulse", "wristtoback", "wristtothumb", "wristtopinky")):
        add(0xE07C + k, n, "wristto")
    for k, d in enumerate(DIRECTIONS_18):
        add(0xE080 + k, "move" + d, "move")
    for k, d in enumerate(CIRCLE_AXES):
        add(0xE092 + k, "circle" + d, "circle")
    for k, n in enumerate(("fingerplay", "nodding", "swinging", "twisting", "stircw", "stirccw")):
        add(0xE0A4 + k, n, "wrist")
    add(0xE0AA, "replace", "replace")
    add(0xE0AD, "movecross", "movecross")
    add(0xE0AE, "moveX", "movecross")
    add(0xE0AF, "nomotion", "nomotion")
    for k, d in enumerate(CLOCK):
        add(0xE0B0 + k, "clock" + d, "clock")
    for k, d in enumerate(("l", "u", "r", "d")):
        add(0xE0B9 + k, "arc" + d, "arc")
    add(0xE0BD, "wavy", "wave")
    add(0xE0BE, "zigzag", "wave")
    for k, d in enumerate(("h", "ur", "v", "ul")):
        add(0xE0C0 + k, "ellipse" + d, "ellipse")
    add(0xE0C4, "increasing", "grow")
    add(0xE0C5, "decreasing", "grow")
    add(0xE0C6, "smallmod", "size")
    add(0xE0C7, "largemod", "size")
    for k, n in enumerate(("fast", "slow", "tense", "rest", "halt")):
        add(0xE0C8 + k, n, "manner")
    for k, n in enumerate(("close", "touch", "interlock", "cross", "armextended", "behind", "brushing")):
        add(0xE0D0 + k, n, "contact")
    for k, n in enumerate(
        (
            "repeatfromstart",
            "repeatfromstartseveral",
            "repeatcontinue",
            "repeatcontinueseveral",
            "repeatreverse",
        )
    ):
        add(0xE0D8 + k, n, "repeat")
    add(0xE0DD, "alternatingmotion", "alternating")
    for k, n in enumerate(("seq", "par", "fusion")):
        add(0xE0E0 + 2 * k, n + "begin", "open")
        add(0xE0E1 + 2 * k, n + "end", "close")
    add(0xE0E6, "between", "between")
    add(0xE0E7, "plus", "plus")
    add(0xE0E8, "symmpar", "symmetry")
    add(0xE0E9, "symmlr", "symmetry")
    add(0xE0EA, "nondominant", "nondominant")
    add(0xE0EB, "nonipsi", "nonipsi")
    add(0xE0EC, "etc", "etc")
    add(0xE0ED, "orirelative", "orirelative")
    add(0xE0F0, "mime", "mime")
    add(0xE0F1, "version40", "version")
    for code, n in ((0x20, "space"), (0x21, "exclaim"), (0x2C, "comma"), (0x2E, "fullstop"), (0x3F, "query")):
        add(code, n, "punctuation")
    add(0x7B, "altbegin", "alt")
    add(0x7C, "metaalt", "alt")
    add(0x7D, "altend", "alt")
    return out


SYMBOLS: tuple[Symbol, ...] = tuple(_table())
BY_CODE: dict[int, Symbol] = {s.code: s for s in SYMBOLS}
BY_NAME: dict[str, Symbol] = {s.name.lower(): s for s in SYMBOLS}


def symbol_for_char(ch: str) -> Symbol | None:
    return BY_CODE.get(ord(ch))


def symbol_named(name: str) -> Symbol | None:
    """A symbol by SiGML name, with or without the "ham" prefix, any case."""
    key = name.strip().lower()
    return BY_NAME.get(key) or BY_NAME.get("ham" + key)


def to_text(names: list[str]) -> str:
    """HamNoSys 4 Unicode text of SiGML symbol names."""
    out = []
    for n in names:
        s = symbol_named(n)
        if s is None:
            raise KeyError(f"unknown HamNoSys symbol name {n!r}")
        out.append(chr(s.code))
    return "".join(out)
