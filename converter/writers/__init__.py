"""Writers: animation GLB/glTF for the avatar, BVH (via converter.bvh), upstream animation JSON."""

from __future__ import annotations

import json
from pathlib import Path

from ..motion import Motion
from ..skeleton import Skeleton
from .glb import on_avatar, write_glb, write_gltf
from .upstream_json import write_upstream_json

FORMATS = ("glb", "gltf", "bvh", "json")


def write_bvh_bytes(motion: Motion, bvh_format: object | None = None) -> bytes:
    from ..bvh import write_bvh  # lazy: the BVH stack is only needed for BVH output

    return write_bvh(motion, bvh_format).encode("utf-8")


def _avatar(avatar_skeleton: Skeleton | None) -> Skeleton:
    if avatar_skeleton is not None:
        return avatar_skeleton
    from ..avatar import load_avatar_skeleton

    return load_avatar_skeleton()


def write_motion(
    motion: Motion,
    fmt: str,
    *,
    avatar_skeleton: Skeleton | None = None,
    embed_avatar: Path | str | None = None,
    bvh_format: object | None = None,
    rig: object | None = None,
) -> bytes:
    """Encode a motion as `fmt`: "glb" | "gltf" (for the avatar, retargeted when on another rig;
    `embed_avatar`: path of the avatar GLB to include), "bvh" (on the rig of `bvh_format`, a BVH
    dictionary's `meta["bvh_format"]`; without it on the avatar's skeleton), "json" (upstream's
    animation JSON: on `rig`, a dictionary's own `converter.rigs.Rig`, when the motion is on it, else on
    upstream's reference rig; see converter/writers/upstream_json.py)."""
    fmt = fmt.lower().lstrip(".")
    if fmt in ("glb", "gltf"):
        writer = write_glb if fmt == "glb" else write_gltf
        return writer(motion, _avatar(avatar_skeleton), embed_avatar)
    if fmt == "bvh":
        if bvh_format is None:
            motion = on_avatar(motion, _avatar(avatar_skeleton))
        return write_bvh_bytes(motion, bvh_format)
    if fmt == "json":
        return json.dumps(write_upstream_json(motion, rig), separators=(",", ":")).encode("utf-8")
    raise ValueError(f"unknown output format {fmt!r}: choose one of {', '.join(FORMATS)}")


__all__ = ["FORMATS", "write_glb", "write_gltf", "write_motion", "write_upstream_json"]
