"""Fingerspelling fallback: an unknown gloss spelled with the finger alphabet (`fa:`) and digits (`num:`)."""

from __future__ import annotations

from ..gloss import GlossRef, Lexicon

# German finger alphabet extras (as the upstream dictionary names them), longest first.
_MULTI = (("SCH", "SCH"), ("Ä", "AUM"), ("Ö", "OUM"), ("Ü", "UUM"), ("\u1e9e", "SS"))


def spell(name: str, lexicon: Lexicon) -> list[GlossRef] | None:
    """The letters and digits of `name` as glosses the lexicon has, or None when one is missing.

    Only the gloss proper is spelled: a parenthesised modifier (`KOMMEN(-von-hinten)`) and any
    character that is not a letter or digit are left out.
    """
    word = name.split("(", 1)[0] if not name.startswith("(") else name
    word = word.replace("ß", "\u1e9e").upper()  # "ß".upper() is "SS": keep it one letter (capital ẞ)
    parts: list[GlossRef] = []
    i = 0
    while i < len(word):
        for seq, letter in _MULTI:
            if word.startswith(seq, i) and lexicon.nominal(GlossRef("fa", letter)) is not None:
                parts.append(GlossRef("fa", letter))
                i += len(seq)
                break
        else:
            ch = word[i]
            i += 1
            if ch.isdigit():
                parts.append(GlossRef("num", ch))
            elif ch.isalpha():
                parts.append(GlossRef("fa", ch))
            else:
                continue
            if lexicon.nominal(parts[-1]) is None:
                return None
    return parts or None
