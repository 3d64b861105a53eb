"""What an avatar GLB contains: joints and their roles, morph targets, geometry counts, credits."""

from __future__ import annotations

from pathlib import Path

import pygltflib as gl

from ..skeleton import Skeleton
from . import load_avatar_skeleton


def avatar_info(path: str | Path, skeleton: Skeleton | None = None) -> dict:
    """Summary of a GLB avatar; roles come from the avatar skeleton (assets/avatar/skeleton.json)."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such avatar file (build it with `mms-player avatar build`)")
    try:
        gltf = gl.GLTF2.load(str(p))
    except Exception as exc:  # pygltflib raises assorted errors on non-glTF input
        raise ValueError(f"{p}: not a glTF/GLB file ({exc})") from None
    if gltf is None or not gltf.skins:
        raise ValueError(f"{p}: no skin: not a rigged avatar")
    role_of = (skeleton or load_avatar_skeleton()).role_of
    joint_names = [gltf.nodes[j].name for j in gltf.skins[0].joints]
    body = next((n for n in gltf.nodes if n.name == "Body" and n.mesh is not None), None)
    morphs: list[str] = []
    if body is not None:
        extras = gltf.meshes[body.mesh].extras or {}
        morphs = list(extras.get("targetNames", []))
    vertices = triangles = 0
    for mesh in gltf.meshes:
        for prim in mesh.primitives:
            vertices += gltf.accessors[prim.attributes.POSITION].count
            triangles += gltf.accessors[prim.indices].count // 3
    return {
        "path": str(p.resolve()),
        "size_bytes": p.stat().st_size,
        "joints": [{"name": n, "role": role_of.get(n)} for n in joint_names],
        "morph_node": body.name if body is not None else None,
        "morph_targets": morphs,
        "meshes": [m.name for m in gltf.meshes],
        "materials": [m.name for m in gltf.materials],
        "vertices": vertices,
        "triangles": triangles,
        "copyright": gltf.asset.copyright,
        "credits": gltf.asset.extras or {},
    }
