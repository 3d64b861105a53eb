"""What a dictionary entry made from notation shows beside its preview (GET /api/dictionary)."""

from __future__ import annotations

from collections.abc import Mapping

from .symbols import symbol_for_char


def notation_fields(extra: Mapping[str, object]) -> dict[str, object]:
    """hamnosys (HamNoSys 4 text), hamnosys_names (its SiGML symbol names, readable without a HamNoSys
    font), signwriting (FSW), words (German) and description, where the entry has them; else {}."""
    ham = extra.get("hamnosys")
    if not isinstance(ham, str) or not ham:
        return {}
    names = [s.short for s in (symbol_for_char(c) for c in ham) if s is not None]
    return {"hamnosys": ham, "hamnosys_names": " ".join(names), "signwriting": extra.get("signwriting") or "",
            "words": list(extra.get("words") or []), "description": str(extra.get("description", ""))}
