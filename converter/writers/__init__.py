"""Writers: animation GLB/glTF for the avatar, BVH (via converter.bvh), upstream animation JSON."""

from __future__ import annotations

import json
from pathlib import Path

from ..motion import Motion
from ..skeleton import Skeleton
from .glb import write_glb, write_gltf
from .upstream_json import write_upstream_json

FORMATS = ("glb", "gltf", "bvh", "json")


def write_bvh_bytes(motion: Motion) -> bytes:
    from ..bvh import write_bvh  # lazy: the BVH stack is only needed for BVH output

    return write_bvh(motion).encode("utf-8")


def write_motion(
    motion: Motion,
    fmt: str,
    *,
    avatar_skeleton: Skeleton | None = None,
    embed_avatar: Path | str | None = None,
    bvh_skeleton: Skeleton | None = None,
) -> bytes:
    """Encode a motion as `fmt`: "glb" | "gltf" (for the avatar, retargeted when on another rig;
    `embed_avatar`: path of the avatar GLB to include), "bvh" (on the motion's own rig, or on
    `bvh_skeleton` after retargeting), "json" (upstream's animation JSON)."""
    fmt = fmt.lower().lstrip(".")
    if fmt in ("glb", "gltf"):
        if avatar_skeleton is None:
            from ..avatar import load_avatar_skeleton

            avatar_skeleton = load_avatar_skeleton()
        writer = write_glb if fmt == "glb" else write_gltf
        return writer(motion, avatar_skeleton, embed_avatar)
    if fmt == "bvh":
        if bvh_skeleton is not None and bvh_skeleton.names != motion.skeleton.names:
            from ..retarget import retarget

            motion = retarget(motion, bvh_skeleton)
        return write_bvh_bytes(motion)
    if fmt == "json":
        return json.dumps(write_upstream_json(motion), separators=(",", ":")).encode("utf-8")
    raise ValueError(f"unknown output format {fmt!r}: choose one of {', '.join(FORMATS)}")


__all__ = ["FORMATS", "write_glb", "write_gltf", "write_motion", "write_upstream_json"]
