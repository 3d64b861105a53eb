"""`.pose` files -> a dictionary folder in our format, on an avatar skeleton.

Every file is read and solved before anything is written: a bad file stops the import with an error
naming it, and the output folder is left as it was.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..dictionary.base import Source
from ..dictionary.store import ClipRecord, DictionaryError, write_dictionary
from ..gloss import GlossRef
from ..skeleton import Skeleton
from .format import PoseFile, read_pose
from .solve import SolveOptions, solve_poses


@dataclass(frozen=True)
class PoseItem:
    """One recording to import: its landmarks, gloss and provenance."""

    pose: PoseFile
    gloss: GlossRef
    source: Source
    licence: str = ""
    extra: dict = field(default_factory=dict)


def pose_files(sources: Sequence[str | Path]) -> list[Path]:
    """The `.pose` files named, or found (sorted) in the folders named."""
    out: list[Path] = []
    for s in sources:
        p = Path(s)
        if p.is_dir():
            found = sorted(p.rglob("*.pose"))
            if not found:
                raise DictionaryError(f"{p}: no .pose files in this folder")
            out += found
        elif p.exists():
            out.append(p)
        else:
            raise DictionaryError(f"{p}: no such file or folder")
    return out


def read_index(path: str | Path) -> dict[str, str]:
    """An index CSV (columns `path` and `glosses`, as the sign.mt lexicons have) -> {path: gloss}."""
    p = Path(path)
    try:
        with p.open(encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DictionaryError(f"{p}: cannot read the index: {exc}") from None
    if rows and not {"path", "glosses"} <= set(rows[0]):
        raise DictionaryError(f"{p}: the index needs columns 'path' and 'glosses' (has {', '.join(rows[0])})")
    return {r["path"].strip(): r["glosses"].strip() for r in rows if r.get("path") and r.get("glosses")}


def gloss_for(path: Path, index: dict[str, str] | None) -> GlossRef:
    """The gloss of a file: its index row (matched by relative path's tail, or file name), or its stem."""
    if index:
        posix = path.as_posix()
        for key, gloss in index.items():
            if posix.endswith("/" + key) or posix == key or path.name == Path(key).name:
                return GlossRef.parse(gloss)
    return GlossRef.parse(path.stem)


def import_items(items: Sequence[PoseItem], out: str | Path, skeleton: Skeleton, meta: dict,
                 options: SolveOptions | None = None, base=None) -> Path:
    """Solve every item (one batch), then write the dictionary folder. Returns the index path."""
    seen: dict[GlossRef, str] = {}
    for it in items:
        if it.gloss in seen:
            raise DictionaryError(f"{it.pose.path}: gloss {it.gloss} again (already from {seen[it.gloss]})")
        seen[it.gloss] = it.pose.path
    motions = solve_poses([it.pose for it in items], skeleton, base, options)
    clips = [ClipRecord(it.gloss, m, source=it.source, licence=it.licence, recorded=True,
                        description=f"recorded: MediaPipe Holistic landmarks of {Path(it.pose.path).name}",
                        extra={**it.extra, "stroke": [0.0, round(m.duration, 4)]})
             for it, m in zip(items, motions, strict=True)]
    return write_dictionary(out, skeleton, clips, {**meta, "synthetic": False})


def import_pose_files(sources: Sequence[str | Path], out: str | Path, skeleton: Skeleton,
                      index: str | Path | None = None, options: SolveOptions | None = None,
                      licence: str = "", base=None) -> Path:
    """`mms-player dictionary import-pose`: files or folders of `.pose` -> a dictionary folder."""
    files = pose_files(sources)
    table = read_index(index) if index is not None else None
    items = [PoseItem(read_pose(f), gloss_for(f, table), Source(file=str(f)), licence) for f in files]
    meta = {"name": Path(out).name, "description": f"imported from {len(files)} .pose file(s)",
            "licence": licence or "as the recordings'", "source": ", ".join(str(s) for s in sources),
            "notes": "recorded MediaPipe Holistic landmarks solved onto the avatar "
                     "(mms-player dictionary import-pose)"}
    return import_items(items, out, skeleton, meta, options, base)
