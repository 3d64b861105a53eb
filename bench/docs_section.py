"""A benchmark's figures as one section of a doc: the section from its heading to the next `## `
heading is replaced (or appended when the doc lacks it); the rest of the doc is kept."""

from __future__ import annotations

from pathlib import Path


def write_section(doc: Path, heading: str, text: str) -> None:
    body = doc.read_text(encoding="utf-8") if doc.exists() else ""
    block = f"{heading}\n\n{text.rstrip(chr(10))}\n"
    if heading in body:
        start = body.index(heading)
        nxt = body.find("\n## ", start + len(heading))
        body = body[:start] + block + ("\n" + body[nxt + 1:] if nxt >= 0 else "")
    else:
        body = body.rstrip("\n") + "\n\n" + block
    doc.write_text(body, encoding="utf-8")
