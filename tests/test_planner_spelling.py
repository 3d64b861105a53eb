"""Fingerspelling: letters, German extras, digits; modifiers and punctuation left out."""

from __future__ import annotations

from converter.gloss import GlossRef
from converter.timeline.lexicon import TableLexicon
from converter.timeline.spelling import spell

LEX = TableLexicon({f"fa:{x}": 30 for x in ["A", "B", "C", "H", "S", "SCH", "UUM", "SS", "T", "E"]}
                   | {"num:1": 30, "num:2": 30})


def names(parts):
    return [str(p) for p in parts] if parts else parts


def test_letters_digits_and_extras() -> None:
    assert names(spell("Bach", LEX)) == ["fa:B", "fa:A", "fa:C", "fa:H"]
    assert names(spell("SCHÜSSE", LEX)) == ["fa:SCH", "fa:UUM", "fa:S", "fa:S", "fa:E"]
    assert names(spell("ß", LEX)) == ["fa:SS"]
    assert names(spell("B12", LEX)) == ["fa:B", "num:1", "num:2"]


def test_modifiers_and_punctuation_are_not_spelled() -> None:
    assert names(spell("BACH(-fluss)", LEX)) == ["fa:B", "fa:A", "fa:C", "fa:H"]
    assert names(spell("A-B", LEX)) == ["fa:A", "fa:B"]


def test_missing_letter_or_nothing_to_spell() -> None:
    assert spell("BAD", LEX) is None  # no fa:D
    assert spell("--", LEX) is None
    assert spell("SCH", TableLexicon({"fa:S": 30, "fa:C": 30, "fa:H": 30})) == [
        GlossRef("fa", "S"), GlossRef("fa", "C"), GlossRef("fa", "H")]
