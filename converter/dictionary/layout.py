"""Where a folder of clip files keeps each gloss: upstream's layouts, for every file-per-gloss source
(BVH, .blend, glTF clips). The listing is made once; gloss text never becomes a path afterwards."""

from __future__ import annotations

from pathlib import Path

from ..gloss import DEFAULT_CLASS, GlossRef
from .store import DictionaryError

TRIMMED = "trimmed"  # upstream keeps the cut clips of a class in <class>/trimmed/


def list_clip_files(root: Path, suffixes: tuple[str, ...]) -> dict[GlossRef, Path]:
    """gloss -> file: `<root>/<class>/<GLOSS>.ext`, `<root>/<class>/trimmed/<GLOSS>.ext`, files directly
    in `<root>` (class `signs`); `root` may also be one file (class `signs`). Suffixes in lower case;
    hidden files are skipped. Two files for one gloss are an error."""
    def ok(p: Path) -> bool:
        return p.is_file() and p.suffix.lower() in suffixes and not p.name.startswith(".")

    root = Path(root).resolve()
    if root.is_file():
        return {GlossRef(DEFAULT_CLASS, root.stem): root} if ok(root) else {}
    found = [(DEFAULT_CLASS, f) for f in root.iterdir() if ok(f)]
    for sub in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        found += [(sub.name, f) for f in sub.iterdir() if ok(f)]
        if (sub / TRIMMED).is_dir():
            found += [(sub.name, f) for f in (sub / TRIMMED).iterdir() if ok(f)]
    out: dict[GlossRef, Path] = {}
    for cls, f in sorted(found, key=lambda cf: (cf[0], cf[1].name)):
        gloss = GlossRef(cls, f.stem)
        if gloss in out:
            raise DictionaryError(f"{root}: gloss {gloss} has two files: {out[gloss]} and {f}")
        out[gloss] = f
    return out
