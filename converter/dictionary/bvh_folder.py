"""A dictionary that is a folder of BVH files: `<class>/<GLOSS>.bvh` (the upstream layout,
converter/dictionary/layout.py), or any
layout described by a mapping file (CSV or JSON: gloss, class -> file relative to the folder).

The index is built once from the listing (or the mapping) and holds the file of every gloss: gloss
text is never turned into a path at look-up time. Only each file's MOTION header is read up front
(frames, frame time); clips are parsed when first asked for. The first clip's BvhFormat is kept in
`dictionary.meta["bvh_format"]` so that BVH export can write on the same rig.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from ..bvh import BvhError, BvhFormat, peek_bvh, read_bvh
from ..gloss import GlossRef
from ..motion import Motion
from ..rigs import RigProfile
from ..skeleton import Skeleton
from .base import Dictionary, Entry
from .layout import list_clip_files
from .store import DictionaryError


def load_bvh_folder(
    path: str | Path,
    mapping: str | Path | None = None,
    units: str | float | None = None,
    up: str | None = None,
    profile: RigProfile | None = None,
) -> Dictionary:
    """A Dictionary over the BVH files of `path` (see the module docstring). `profile`: the rig's
    role map when its names are not auto-detected (a user's file, `converter.rigs.load_profile`).
    DictionaryError when the folder, the mapping or a file is unusable (the message names it)."""
    folder = Path(path)
    if not folder.is_dir():
        raise DictionaryError(f"{folder}: not a folder")
    if mapping is not None:
        files = _from_mapping(folder, Path(mapping))
    else:  # <class>/<GLOSS>.bvh (or <class>/trimmed/...), files directly in the folder are `signs`
        files = list_clip_files(folder, (".bvh",))
    if not files:
        raise DictionaryError(f"{folder}: no BVH files (expected <class>/<GLOSS>.bvh)")
    root = folder.resolve()
    entries = []
    for gloss, file in files.items():
        try:
            frames, fps = peek_bvh(file)
        except BvhError as e:
            raise DictionaryError(str(e)) from None
        entries.append(Entry(gloss, frames, fps, source=file.relative_to(root).as_posix(), recorded=True))
    first = min(files)
    try:
        head = read_bvh(files[first], units=units, up=up, profile=profile)
    except BvhError as e:
        raise DictionaryError(str(e)) from None
    fmt, skeleton = head.format, head.skeleton
    loader = _ClipLoader(files, fmt, skeleton, profile)
    return Dictionary(
        skeleton,
        entries,
        loader,
        name=folder.name,
        meta={"format": "bvh-folder", "bvh_format": fmt, "path": str(folder), "profile": fmt.profile},
    )


class _ClipLoader:
    """Reads one gloss's file, with the dictionary's units and axes, onto the dictionary's skeleton."""

    def __init__(
        self, files: dict[GlossRef, Path], fmt: BvhFormat, skeleton: Skeleton, profile: RigProfile | None
    ) -> None:
        self._files = dict(files)
        self._fmt = fmt
        self._skeleton = skeleton
        self._profile = profile

    def __call__(self, entry: Entry) -> Motion:
        file = self._files[entry.gloss]  # from the listing: the gloss text is only a key
        try:
            clip = read_bvh(file, units=self._fmt.unit, up=self._fmt.up, left=self._fmt.left,
                            profile=self._profile)
        except BvhError as e:
            raise DictionaryError(str(e)) from None
        from ..retarget import onto  # another rig, or other proportions: bring it onto the dictionary's

        return onto(clip.motion, self._skeleton)


def _from_mapping(folder: Path, mapping: Path) -> dict[GlossRef, Path]:
    rows = _mapping_rows(mapping)
    root = folder.resolve()
    out: dict[GlossRef, Path] = {}
    for where, gloss_text, cls, rel in rows:
        if not gloss_text:
            raise DictionaryError(f"{mapping}, {where}: the gloss is empty")
        gloss = GlossRef(cls, gloss_text) if cls else GlossRef.parse(gloss_text)
        if not rel:
            raise DictionaryError(f"{mapping}, {where}: no file given for gloss {gloss}")
        file = (root / rel).resolve()
        if not file.is_relative_to(root):
            raise DictionaryError(f"{mapping}, {where}: file {rel!r} is outside the dictionary folder")
        if not file.is_file():
            raise DictionaryError(f"{mapping}, {where}: file {rel!r} does not exist")
        if gloss in out:
            raise DictionaryError(f"{mapping}, {where}: gloss {gloss} is listed twice")
        out[gloss] = file
    return out


def _mapping_rows(mapping: Path) -> list[tuple[str, str, str, str]]:
    """(where, gloss, class, file) from a CSV (columns gloss, class, file) or a JSON mapping: a list of
    {"gloss", "class", "file"} objects, or an object {"cls:GLOSS": "file"}."""
    try:
        text = mapping.read_text(encoding="utf-8-sig")
    except OSError as e:
        raise DictionaryError(f"{mapping}: cannot read the mapping file ({e.strerror})") from None
    if mapping.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise DictionaryError(f"{mapping}: not valid JSON ({e})") from None
        if isinstance(data, dict):
            return [(f"key {k!r}", str(k), "", str(v)) for k, v in data.items()]
        if not isinstance(data, list) or not all(isinstance(r, dict) for r in data):
            raise DictionaryError(
                f"{mapping}: expected a list of {{gloss, class, file}} objects or an object"
            )
        return [
            (
                f"item {i + 1}",
                str(r.get("gloss", "")).strip(),
                str(r.get("class", "") or "").strip(),
                str(r.get("file", "") or "").strip(),
            )
            for i, r in enumerate(data)
        ]
    try:
        df = pd.read_csv(
            mapping, dtype=str, keep_default_na=False, skipinitialspace=True, encoding="utf-8-sig"
        )
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise DictionaryError(f"{mapping}: not a readable CSV mapping ({e})") from None
    cols = {c.strip().lower(): c for c in df.columns}
    missing = [c for c in ("gloss", "file") if c not in cols]
    if missing:
        raise DictionaryError(
            f"{mapping}: the CSV mapping needs columns gloss, file (and optionally class); missing {missing}"
        )
    get = lambda row, c: str(row[cols[c]]).strip() if c in cols else ""  # noqa: E731
    return [(f"line {i + 2}", get(r, "gloss"), get(r, "class"), get(r, "file")) for i, r in df.iterrows()]
