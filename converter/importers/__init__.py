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

from ..dictionary.layout import list_clip_files
from ..dictionary.store import ClipRecord, DictionaryError
from ..gloss import GlossRef
from ..retarget import onto
from ..rigs import Rig, RigProfile
from ..skeleton import Skeleton

BLEND_SUFFIXES = (".blend",)
GLTF_SUFFIXES = (".glb", ".gltf", ".vrma")


@dataclass(frozen=True, eq=False)
class ImportedDictionary:
    skeleton: Skeleton
    clips: list[ClipRecord]
    kind: str  # "blend" | "gltf"
    rig: Rig | None = None
    warnings: tuple[str, ...] = field(default=())


def find_importer(source: Path) -> Callable[..., ImportedDictionary] | None:
    """The importer for `source` when it holds .blend or glTF clips; None (a BVH folder, or another
    importer's) otherwise. A folder mixing kinds is refused: one dictionary is one rig and one kind."""
    kinds = {name: bool(list_clip_files(source, suffixes)) for name, suffixes in
             (("blend", BLEND_SUFFIXES), ("gltf", GLTF_SUFFIXES), ("bvh", (".bvh",)))}
    found = [k for k, present in kinds.items() if present]
    if len(found) > 1:
        raise DictionaryError(f"{source}: holds {' and '.join(found)} clips; import one kind at a time")
    return {"blend": import_blend, "gltf": import_gltf}.get(found[0]) if found else None


def _need_roles(skeleton: Skeleton, where: Path) -> None:
    if not skeleton.roles:
        raise DictionaryError(f"{where}: the rig was not recognised (no joint roles); give --rig-profile "
                              "FILE, or use a known rig's bone names (upstream Bone_*, MPFB, Mixamo, VRM)")


def import_blend(source: Path, profile: RigProfile | None = None, **_: object) -> ImportedDictionary:
    """Every .blend of `source` (see the module docstring), read by Blender; on the first file's rig."""
    from ..blender import BlenderError
    from .blend import read_blend_files

    files = list_clip_files(source, BLEND_SUFFIXES)
    try:
        clips = read_blend_files(list(files.values()), profile, what=str(source))
    except BlenderError as e:
        raise DictionaryError(str(e)) from None
    first = clips[0]
    _need_roles(first.skeleton, first.source)
    records = [ClipRecord(g, onto(c.motion, first.skeleton), source=_rel(c.source, source))
               for g, c in zip(files, clips, strict=True)]
    warnings = tuple(w for c in clips for w in c.warnings)
    return ImportedDictionary(first.skeleton, records, "blend", first.rig, warnings)


def import_gltf(source: Path, profile: RigProfile | None = None, fps: float = 60.0,
                **_: object) -> ImportedDictionary:
    """Every glTF/GLB/VRMA clip of `source`; on the first file's skeleton."""
    from .gltf_clips import clips_from_gltf
    from .gltf_nodes import GltfError

    files = list_clip_files(source, GLTF_SUFFIXES)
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
            records.append(ClipRecord(g, onto(c.motion, skeleton), source=_rel(f, source)))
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
