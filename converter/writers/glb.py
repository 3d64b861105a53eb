"""Animation glTF/GLB for the avatar: channels on the joint nodes by name, face weights on "Body".

Compact: rotations are normalized shorts and face weights normalized bytes (both core glTF 2.0
sampler outputs); joints that never leave their rest pose get no channel, constant ones one key;
all channels share one time accessor. With `embed_avatar` the avatar GLB's own nodes, meshes and
textures are kept and the animation added: one self-contained file any glTF viewer plays.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..face import ARKIT_BLENDSHAPES
from ..motion import Motion
from ..nonmanual.spans import build_spans
from ..skeleton import Skeleton
from .gltf_pack import Packer, pack_glb, pack_gltf, read_glb

ANIMATION_NAME = "mms"
BODY_NODE = "Body"
_STILL = 1.0 / 32767  # below one quantisation step a joint is not moving


def annotation_dicts(motion: Motion) -> list[dict]:
    return [
        {"row": a.row, "gloss": a.gloss, "start": round(a.start, 6), "end": round(a.end, 6), "hold": a.hold,
         "part_of": a.part_of, "inflections": list(a.inflections)}
        for a in motion.annotations
    ]


def on_avatar(motion: Motion, avatar: Skeleton) -> Motion:
    """The motion on the avatar's skeleton (retargeted when it was made on another rig)."""
    if motion.skeleton.names == avatar.names:
        return motion
    from ..retarget import retarget  # lazy: only for motion made on another rig

    return retarget(motion, avatar)


def continuous_quats(q: np.ndarray) -> np.ndarray:
    """Quaternions (T, J, 4) with signs chosen so consecutive frames are in the same hemisphere."""
    q = np.array(q, dtype=float, copy=True)
    if len(q) > 1:
        flips = np.sum(q[1:] * q[:-1], axis=-1) < 0
        sign = np.cumprod(np.where(flips, -1.0, 1.0), axis=0)
        q[1:] *= sign[..., None]
    return q


def _quantise_unit(x: np.ndarray) -> np.ndarray:
    return np.round(np.clip(x, -1, 1) * 32767).astype(np.int16)


def _add_animation(doc: dict, packer: Packer, motion: Motion, node_of: dict[str, int],
                   rest: dict[str, np.ndarray], body: int | None) -> None:
    T = motion.frames
    times = (np.arange(T) / motion.fps).astype(np.float32)
    t_all = packer.accessor(times, min_max=True)
    t_one = packer.accessor(times[:1], min_max=True)
    samplers, channels = [], []

    def channel(node: int, path: str, out: int, keys: int) -> None:
        samplers.append({"input": t_all if keys > 1 else t_one, "output": out, "interpolation": "LINEAR"})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    quats = continuous_quats(motion.rotations)
    for j, name in enumerate(motion.skeleton.names):
        if name not in node_of:
            continue
        q = quats[:, j]
        rest_q = rest[name]
        moving = np.abs(q - q[:1]).max() > _STILL
        if not moving and min(np.abs(q[0] - rest_q).max(), np.abs(q[0] + rest_q).max()) <= _STILL:
            continue
        keys = q if moving else q[:1]
        channel(node_of[name], "rotation", packer.accessor(_quantise_unit(keys), normalized=True), len(keys))
    root = motion.root_translation.astype(np.float32)
    name0 = motion.skeleton.names[0]
    if name0 in node_of:
        moving = np.abs(root - root[:1]).max() > 1e-6
        keys = root if moving else root[:1]
        channel(node_of[name0], "translation", packer.accessor(keys), len(keys))
    if body is not None and T:
        w = np.round(np.clip(motion.face, 0, 1) * 255).astype(np.uint8)
        if w.any():
            moving = bool(np.any(w != w[:1]))
            keys = w if moving else w[:1]
            out = packer.accessor(keys.reshape(-1), normalized=True)
            channel(body, "weights", out, len(keys))
    anim = {"name": ANIMATION_NAME, "samplers": samplers, "channels": channels,
            "extras": {"rows": annotation_dicts(motion), "duration": motion.duration, "fps": motion.fps}}
    spans = build_spans(motion.annotations)
    if spans:  # the non-manual extension's spans (the editor's lane); absent without them
        anim["extras"]["nonmanuals"] = [s.to_dict() for s in spans]
    if not channels:  # glTF needs at least one channel: key the root's rest rotation once
        anim["samplers"] = [{"input": t_one, "output": packer.accessor(
            _quantise_unit(np.array([[0.0, 0, 0, 1]])), normalized=True)}]
        anim["channels"] = [{"sampler": 0, "target": {"node": node_of[name0], "path": "rotation"}}]
    doc.setdefault("animations", []).append(anim)


def _skeleton_doc(avatar: Skeleton) -> tuple[dict, Packer, dict[str, int], int]:
    """A document holding the avatar's joint hierarchy and a stand-in "Body" carrying the 52 face
    morph targets (one point, no visible geometry), so that every channel has a valid target."""
    doc: dict = {"asset": {"version": "2.0", "generator": "mms-player realize"}, "nodes": []}
    for j, name in enumerate(avatar.names):
        node: dict = {"name": name}
        off = avatar.offsets[j]
        if np.any(off):
            node["translation"] = [float(v) for v in off]
        if not np.allclose(avatar.rest_rotations[j], [0, 0, 0, 1]):
            node["rotation"] = [float(v) for v in avatar.rest_rotations[j]]
        kids = [int(k) for k in avatar.children(j)]
        if kids:
            node["children"] = kids
        doc["nodes"].append(node)
    packer = Packer(doc)
    pos = packer.accessor(np.zeros((1, 3), np.float32), min_max=True)
    delta = packer.accessor(np.zeros((1, 3), np.float32), min_max=True)
    n = len(ARKIT_BLENDSHAPES)
    doc["meshes"] = [{"name": BODY_NODE, "primitives": [
        {"attributes": {"POSITION": pos}, "mode": 0, "targets": [{"POSITION": delta}] * n}],
        "weights": [0.0] * n, "extras": {"targetNames": list(ARKIT_BLENDSHAPES)}}]
    doc["nodes"].append({"name": BODY_NODE, "mesh": 0})
    body = len(doc["nodes"]) - 1
    doc["scenes"] = [{"name": "mms", "nodes": [0, body]}]
    doc["scene"] = 0
    return doc, packer, {n: i for i, n in enumerate(avatar.names)}, body


def _embedded_doc(path: Path) -> tuple[dict, Packer, dict[str, int], dict[str, np.ndarray], int | None]:
    doc, blob = read_glb(Path(path).read_bytes())
    if len(doc.get("buffers", [])) != 1:
        raise ValueError(f"{path}: an avatar GLB with exactly one buffer is expected")
    doc.pop("animations", None)
    packer = Packer(doc, blob)
    nodes = doc.get("nodes", [])
    node_of = {n["name"]: i for i, n in enumerate(nodes) if "name" in n}
    rest = {n["name"]: np.asarray(n.get("rotation", [0, 0, 0, 1]), float) for n in nodes if "name" in n}
    body = node_of.get(BODY_NODE)
    if body is not None and "mesh" not in nodes[body]:
        body = None
    return doc, packer, node_of, rest, body


def build_gltf(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None):
    motion = on_avatar(motion, avatar_skeleton)
    if embed_avatar is not None:
        doc, packer, node_of, rest, body = _embedded_doc(Path(embed_avatar))
    else:
        doc, packer, node_of, body = _skeleton_doc(avatar_skeleton)
        rest = {n: avatar_skeleton.rest_rotations[j] for j, n in enumerate(avatar_skeleton.names)}
    _add_animation(doc, packer, motion, node_of, rest, body)
    return doc, packer.blob()


def write_glb(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None) -> bytes:
    """Binary glTF (GLB) bytes: the animation "mms" for the avatar (see the module docstring)."""
    return pack_glb(*build_gltf(motion, avatar_skeleton, embed_avatar))


def write_gltf(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None) -> bytes:
    """The same as text glTF (JSON, the buffer as a data URI)."""
    return pack_gltf(*build_gltf(motion, avatar_skeleton, embed_avatar))
