"""What an avatar GLB contains: joints and their roles, morph targets, geometry counts, credits."""

from __future__ import annotations

from pathlib import Path

from ..gltf import read_gltf
from ..skeleton import Skeleton
from . import load_avatar_skeleton


def avatar_info(path: str | Path, skeleton: Skeleton | None = None) -> dict:
    """Summary of a GLB avatar; roles come from the avatar skeleton (assets/avatar/skeleton.json)."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such avatar file (build it with `mms-player avatar build`)")
    js = read_gltf(p).json  # a GltfError (a ValueError) names the file when it is not glTF
    if not js.get("skins"):
        raise ValueError(f"{p}: no skin: not a rigged avatar")
    role_of = (skeleton or load_avatar_skeleton()).role_of
    nodes, meshes, accessors = js.get("nodes", []), js.get("meshes", []), js["accessors"]
    try:
        joint_names = [nodes[j].get("name") for j in js["skins"][0].get("joints", [])]
        body = next((n for n in nodes if n.get("name") == "Body" and n.get("mesh") is not None), None)
        morphs: list[str] = []
        if body is not None:
            morphs = list((meshes[body["mesh"]].get("extras") or {}).get("targetNames", []))
        vertices = triangles = 0
        for mesh in meshes:
            for prim in mesh.get("primitives", []):
                vertices += accessors[prim["attributes"]["POSITION"]]["count"]
                triangles += accessors[prim["indices"]]["count"] // 3
    except (IndexError, KeyError, TypeError) as exc:
        raise ValueError(f"{p}: its meshes or skin cannot be read ({type(exc).__name__}: {exc})") from None
    asset = js.get("asset", {})
    return {
        "path": str(p.resolve()),
        "size_bytes": p.stat().st_size,
        "joints": [{"name": n, "role": role_of.get(n)} for n in joint_names],
        "morph_node": body["name"] if body is not None else None,
        "morph_targets": morphs,
        "meshes": [m.get("name") for m in meshes],
        "materials": [m.get("name") for m in js.get("materials", [])],
        "vertices": vertices,
        "triangles": triangles,
        "copyright": asset.get("copyright"),
        "credits": asset.get("extras") or {},
    }
