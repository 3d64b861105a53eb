"""Dictionary sources other than BVH folders: Blender files (.blend, upstream's dictionaries) and
glTF/GLB/VRM Animation clips. Each source becomes the same `ImportedDictionary` (a skeleton, one clip
per gloss, the rig when its bone axes are known), which `mms-player dictionary import` writes.

Layouts: a folder `<root>/<class>/trimmed/<GLOSS>.ext` (upstream's), `<root>/<class>/<GLOSS>.ext`, or
files directly in `<root>` (class `signs`); or one file. A glTF file with several animations gives one
gloss per animation (named by the animation), in the class of its folder.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..dictionary.store import ClipRecord, DictionaryError
from ..gloss import DEFAULT_CLASS, GlossRef
from ..motion import Motion
from ..rigs import Rig, RigProfile
from ..skeleton import Skeleton

BLEND_SUFFIXES = (".blend",)
GLTF_SUFFIXES = (".glb", ".gltf", ".vrma")
TRIMMED = "trimmed"  # upstream keeps the cut clips of a class in <class>/trimmed/


@dataclass(frozen=True, eq=False)
class ImportedDictionary:
    skeleton: Skeleton
    clips: list[ClipRecord]
    kind: str  # "blend" | "gltf"
    rig: Rig | None = None
    warnings: tuple[str, ...] = field(default=())


def list_sources(root: Path, suffixes: tuple[str, ...]) -> dict[GlossRef, Path]:
    """gloss -> file for a folder in one of the layouts above (or one file: class `signs`)."""
    def ok(p: Path) -> bool:
        return p.is_file() and p.suffix.lower() in suffixes and not p.name.startswith(".")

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


def find_importer(source: Path) -> Callable[..., ImportedDictionary] | None:
    """The importer for `source` when it holds .blend or glTF clips; None (a BVH folder, or another
    importer's) otherwise."""
    if list_sources(source, BLEND_SUFFIXES):
        return import_blend
    if list_sources(source, GLTF_SUFFIXES):
        return import_gltf
    return None


def _onto(skeleton: Skeleton, motion: Motion) -> Motion:
    """A clip on the dictionary's skeleton (retargeted when made on another rig or proportions)."""
    import numpy as np

    if motion.skeleton.names == skeleton.names and np.allclose(motion.skeleton.offsets, skeleton.offsets,
                                                               atol=1e-6):
        return motion.with_(skeleton=skeleton)
    from ..retarget import retarget

    return retarget(motion, skeleton)


def _need_roles(skeleton: Skeleton, where: Path) -> None:
    if not skeleton.roles:
        raise DictionaryError(f"{where}: the rig was not recognised (no joint roles); give --rig-profile "
                              "FILE, or use a known rig's bone names (upstream Bone_*, MPFB, Mixamo, VRM)")


def import_blend(source: Path, profile: RigProfile | None = None, **_: object) -> ImportedDictionary:
    """Every .blend of `source` (see the module docstring), read by Blender; on the first file's rig."""
    from ..blender import BlenderError
    from .blend import read_blend_files

    files = list_sources(source, BLEND_SUFFIXES)
    try:
        clips = read_blend_files(list(files.values()), profile, what=str(source))
    except BlenderError as e:
        raise DictionaryError(str(e)) from None
    first = clips[0]
    _need_roles(first.skeleton, first.source)
    records = [ClipRecord(g, _onto(first.skeleton, c.motion), source=_rel(c.source, source))
               for g, c in zip(files, clips, strict=True)]
    warnings = tuple(w for c in clips for w in c.warnings)
    return ImportedDictionary(first.skeleton, records, "blend", first.rig, warnings)


def import_gltf(source: Path, profile: RigProfile | None = None, fps: float = 60.0,
                **_: object) -> ImportedDictionary:
    """Every glTF/GLB/VRMA clip of `source`; on the first file's skeleton."""
    from .gltf_clips import clips_from_gltf
    from .gltf_nodes import GltfError

    files = list_sources(source, GLTF_SUFFIXES)
    records: list[ClipRecord] = []
    skeleton = None
    warnings: list[str] = []
    seen: dict[GlossRef, Path] = {}
    for gloss, f in files.items():
        try:
            clips = clips_from_gltf(f, fps=fps, profile=profile)
        except GltfError as e:
            raise DictionaryError(str(e)) from None
        for c in clips:
            g = gloss if len(clips) == 1 else GlossRef(gloss.cls, c.name)
            if g in seen:
                raise DictionaryError(f"{f}: gloss {g} is also in {seen[g]}")
            seen[g] = f
            if skeleton is None:
                skeleton = c.motion.skeleton
                _need_roles(skeleton, f)
            records.append(ClipRecord(g, _onto(skeleton, c.motion), source=_rel(f, source)))
            warnings += c.warnings
    assert skeleton is not None  # files is not empty: find_importer chose this importer
    return ImportedDictionary(skeleton, records, "gltf", None, tuple(warnings))


def _rel(f: Path, root: Path) -> str:
    return f.name if root.is_file() else f.resolve().relative_to(root.resolve()).as_posix()


def write_imported(imported: ImportedDictionary, output: Path, source: Path) -> Path:
    """Write an import as a dictionary in our format (with its rig file when the rig is known)."""
    from ..dictionary.store import write_dictionary

    meta: dict[str, object] = {
        "name": output.name, "description": f"imported from {imported.kind} clips {source}",
        "synthetic": False, "source": str(source), "licence": "as the source's",
        "notes": "converted by mms-player dictionary import"}
    if imported.rig is not None:
        meta["rig"] = imported.rig.to_dict()
    return write_dictionary(output, imported.skeleton, imported.clips, meta)
