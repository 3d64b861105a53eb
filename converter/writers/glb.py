"""Animation glTF/GLB for the avatar: channels on the joint nodes by name, face weights on "Body".

The animation is built at full precision, one key per frame on every joint, then made compact by the
passes of converter/gltf/passes: face weights quantised to normalized bytes, channels of joints that
never leave their rest pose dropped and still ones keyed once, rotations quantised to normalized
shorts. All channels share one time accessor (held ones its first key). With `embed_avatar` the avatar
GLB's own nodes, meshes and textures are kept and the animation added: one self-contained file any
glTF viewer plays.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..captions import caption_text
from ..face import ARKIT_BLENDSHAPES
from ..gltf import Document, GltfError, glb, gltf_text, read_glb
from ..gltf.passes import prune_still_channels, quantise_rotations, quantise_weights
from ..motion import Motion
from ..nonmanual.spans import build_spans
from ..skeleton import Skeleton

ANIMATION_NAME = "mms"
BODY_NODE = "Body"


def annotation_dicts(motion: Motion) -> list[dict]:
    """Which row plays when, with its caption (converter/captions.py; None: no caption) and, only when
    set, `arms`: what domarm / ndomarm play (the editor's arm lanes, the caption of a hold row)."""
    rows = []
    for a in motion.annotations:
        r = {"row": a.row, "gloss": a.gloss, "start": round(a.start, 6), "end": round(a.end, 6),
             "hold": a.hold, "part_of": a.part_of, "inflections": list(a.inflections)}
        if a.arms:
            r["arms"] = [{"side": side, "gloss": text, "hold": hold} for side, text, hold in a.arms]
        rows.append(r)
    for r in rows:
        r["caption"] = caption_text(r)
    return rows


def animation_extras(motion: Motion) -> dict:
    """`animations[0].extras`: which row plays when, the duration, the frame rate, and the non-manual
    extension's spans (the editor's lane) when there are any."""
    extras = {"rows": annotation_dicts(motion), "duration": motion.duration, "fps": motion.fps}
    spans = build_spans(motion.annotations)
    if spans:
        extras["nonmanuals"] = [s.to_dict() for s in spans]
    return extras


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
        flips = np.einsum("tjk,tjk->tj", q[1:], q[:-1]) < 0
        if flips.any():  # the sign flips from the first flip on: only those joints are touched
            sign = np.cumprod(np.where(flips, -1.0, 1.0), axis=0)
            q[1:] *= sign[..., None]
    return q


def add_animation(doc: Document, motion: Motion, node_of: dict[str, int], body: int | None) -> dict:
    """The motion as an animation of `doc` at full precision: every frame keyed on every joint node
    (`node_of`: joint name -> node), the root's translation, the face weights on node `body`."""
    T = motion.frames
    times = (np.arange(T) / motion.fps).astype(np.float32)
    t_all = doc.accessor(times, bounds=True)
    doc.accessor(times[:1], bounds=True)  # the first key, the input of channels held still
    samplers, channels = [], []

    def channel(node: int, path: str, values: np.ndarray) -> None:
        samplers.append({"input": t_all, "output": doc.accessor(values), "interpolation": "LINEAR"})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    quats = continuous_quats(motion.rotations)
    for j, name in enumerate(motion.skeleton.names):
        if name in node_of:
            channel(node_of[name], "rotation", quats[:, j])
    if motion.skeleton.names[0] in node_of:
        channel(node_of[motion.skeleton.names[0]], "translation", motion.root_translation.astype(np.float32))
    if body is not None and T:
        channel(body, "weights", motion.face.reshape(-1))
    anim = {"name": ANIMATION_NAME, "samplers": samplers, "channels": channels,
            "extras": animation_extras(motion)}
    doc.json.setdefault("animations", []).append(anim)
    return anim


def compact(doc: Document, animation: dict) -> None:
    """The passes that make the animation small (see the module docstring); the weights are quantised
    first so that stillness is judged on the bytes written."""
    quantise_weights(doc, animation)
    prune_still_channels(doc, animation)
    quantise_rotations(doc, animation)


def _skeleton_doc(avatar: Skeleton) -> tuple[Document, dict[str, int], int]:
    """A document holding the avatar's joint hierarchy and a stand-in "Body" carrying the 52 face
    morph targets (one point, no visible geometry), so that every channel has a valid target."""
    nodes = []
    # per joint: offset, rest rotation and children tested in one call each (not one per joint)
    moved = np.any(avatar.offsets != 0, axis=1)
    turned = ~np.all(np.isclose(avatar.rest_rotations, [0, 0, 0, 1]), axis=1)  # = not np.allclose
    children: list[list[int]] = [[] for _ in avatar.names]
    for j, p in enumerate(avatar.parents):
        if p >= 0:
            children[int(p)].append(j)
    for j, name in enumerate(avatar.names):
        node: dict = {"name": name}
        if moved[j]:
            node["translation"] = [float(v) for v in avatar.offsets[j]]
        if turned[j]:
            node["rotation"] = [float(v) for v in avatar.rest_rotations[j]]
        kids = children[j]
        if kids:
            node["children"] = kids
        nodes.append(node)
    doc = Document({"asset": {"version": "2.0", "generator": "mms-player realize"}, "nodes": nodes})
    pos = doc.accessor(np.zeros((1, 3), np.float32), bounds=True)
    delta = doc.accessor(np.zeros((1, 3), np.float32), bounds=True)
    n = len(ARKIT_BLENDSHAPES)
    doc.json["meshes"] = [{"name": BODY_NODE, "primitives": [
        {"attributes": {"POSITION": pos}, "mode": 0, "targets": [{"POSITION": delta}] * n}],
        "weights": [0.0] * n, "extras": {"targetNames": list(ARKIT_BLENDSHAPES)}}]
    nodes.append({"name": BODY_NODE, "mesh": 0})
    body = len(nodes) - 1
    doc.json["scenes"] = [{"name": "mms", "nodes": [0, body]}]
    doc.json["scene"] = 0
    return doc, {n: i for i, n in enumerate(avatar.names)}, body


def _embedded_doc(path: Path) -> tuple[Document, dict[str, int], int | None]:
    try:
        doc = read_glb(Path(path).read_bytes(), str(path))
    except OSError as e:
        raise GltfError(f"{path}: cannot be read ({e.strerror})") from None
    if len(doc.buffers) != 1:
        raise GltfError(f"{path}: an avatar GLB with exactly one buffer is expected")
    doc.json.pop("animations", None)
    nodes = doc.json.get("nodes", [])
    node_of = {n["name"]: i for i, n in enumerate(nodes) if "name" in n}
    body = node_of.get(BODY_NODE)
    if body is not None and "mesh" not in nodes[body]:
        body = None
    return doc, node_of, body


def build_document(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None
                   ) -> Document:
    """The animation document for the avatar (see the module docstring)."""
    motion = on_avatar(motion, avatar_skeleton)
    if embed_avatar is not None:
        doc, node_of, body = _embedded_doc(Path(embed_avatar))
    else:
        doc, node_of, body = _skeleton_doc(avatar_skeleton)
    compact(doc, add_animation(doc, motion, node_of, body))
    return doc


def write_glb(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None) -> bytes:
    """Binary glTF (GLB) bytes: the animation "mms" for the avatar (see the module docstring)."""
    return glb(build_document(motion, avatar_skeleton, embed_avatar))


def write_gltf(motion: Motion, avatar_skeleton: Skeleton, embed_avatar: Path | str | None = None) -> bytes:
    """The same as text glTF (JSON, the buffer as a data URI)."""
    return gltf_text(build_document(motion, avatar_skeleton, embed_avatar))
