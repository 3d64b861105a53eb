"""Write the avatar model as a GLB: joint nodes = skeleton joints, skinned "Body" (face morphs) and "Suit".

Built as a converter/gltf Document; the morph targets are stored sparse (converter/gltf/passes/sparse.py).
"""

from __future__ import annotations

import numpy as np

from ..gltf import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, Document, glb
from ..gltf.passes import sparse_morph_targets
from .credits import COPYRIGHT, CREDITS
from .eye_texture import eye_image
from .model import AvatarModel, Part
from .png import encode_png

# name -> (sRGB colour, roughness, double-sided); baseColorFactor is linear, converted below.
BROW_SRGB = (46, 32, 24)  # the eyebrows painted on the skin (converter/avatar/brows.py)
MATERIALS: dict[str, tuple[tuple[int, int, int], float, bool]] = {
    "skin": ((214, 163, 136), 0.62, False),
    "suit": ((52, 60, 78), 0.85, True),  # an open shell: its inside shows through the cuffs and collar
    "eyes": ((255, 255, 255), 0.25, False),
    "teeth": ((226, 220, 204), 0.4, False),
    "tongue": ((176, 92, 96), 0.5, False),
    "eyelashes": ((46, 34, 28), 0.9, True),
}
LINEAR, LINEAR_MIPMAP_LINEAR, CLAMP_TO_EDGE = 9729, 9987, 33071  # sampler enums
TRIANGLES = 4
# Every target sparse, even the few that move every vertex of a small part (the eyes): an unmoved part
# then costs nothing, and tests/test_avatar_glb.py holds the file to it.
SPARSE_RATIO = 1.0


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _materials(doc: Document) -> dict[str, int]:
    index = {}
    for name, (srgb, rough, double) in MATERIALS.items():
        pbr: dict = {"baseColorFactor": [round(float(x), 6) for x in srgb_to_linear(srgb)] + [1.0],
                     "metallicFactor": 0.0, "roughnessFactor": rough}
        if name == "eyes":
            doc.json["samplers"].append({"magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR,
                                         "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE})
            image = doc.image(encode_png(eye_image()), "image/png")
            doc.json["textures"].append({"sampler": len(doc.json["samplers"]) - 1, "source": image})
            pbr["baseColorTexture"] = {"index": len(doc.json["textures"]) - 1}
        material: dict = {"name": name, "pbrMetallicRoughness": pbr}
        if double:
            material["doubleSided"] = True
        doc.json["materials"].append(material)
        index[name] = len(doc.json["materials"]) - 1
    return index


def _primitive(doc: Document, part: Part, material: int) -> dict:
    attributes = {
        "POSITION": doc.accessor(part.positions, target=ARRAY_BUFFER, bounds=True),
        "NORMAL": doc.accessor(part.normals, target=ARRAY_BUFFER),
        "TEXCOORD_0": doc.accessor(part.uvs, target=ARRAY_BUFFER),
        "JOINTS_0": doc.accessor(part.joints, target=ARRAY_BUFFER),
        "WEIGHTS_0": doc.accessor(part.weights, target=ARRAY_BUFFER),
    }
    if part.brows is not None:  # vertex colours multiply the base colour: skin -> brow colour
        ratio = np.clip(srgb_to_linear(BROW_SRGB) / srgb_to_linear(MATERIALS[part.name][0]), 0.0, 1.0)
        rgb = 1.0 - part.brows[:, None] * (1.0 - ratio[None, :])
        rgba = np.round(np.concatenate([rgb, np.ones((len(rgb), 1))], axis=1) * 255).astype(np.uint8)
        attributes["COLOR_0"] = doc.accessor(rgba, target=ARRAY_BUFFER, normalized=True)
    targets = [{"POSITION": doc.accessor(dp, bounds=True), "NORMAL": doc.accessor(dn)}
               for dp, dn in part.morphs]
    prim = {"attributes": attributes,
            "indices": doc.accessor(part.triangles.ravel(), target=ELEMENT_ARRAY_BUFFER),
            "material": material, "mode": TRIANGLES}
    if targets:
        prim["targets"] = targets
    return prim


def avatar_document(model: AvatarModel) -> Document:
    """The avatar as a glTF document (see the module docstring)."""
    skel = model.skeleton
    doc = Document({
        "asset": {"version": "2.0", "generator": "mms-player avatar build", "copyright": COPYRIGHT,
                  "extras": CREDITS},
        "scene": 0, "scenes": [], "nodes": [], "meshes": [], "skins": [], "materials": [], "textures": [],
        "samplers": [], "images": [],
    })
    nodes = doc.json["nodes"]
    # Joint j is node j: translation = rest offset, no rotation (world-aligned identity rests).
    for j, name in enumerate(skel.names):
        node: dict = {"name": name, "translation": [float(x) for x in skel.offsets[j]]}
        children = [int(c) for c in skel.children(j)]
        if children:
            node["children"] = children
        nodes.append(node)
    _, world = skel.rest_world()
    ibm = np.tile(np.eye(4), (skel.joint_count, 1, 1))
    ibm[:, :3, 3] = -world
    # glTF matrices are column-major: write each matrix transposed.
    ibm_acc = doc.accessor(ibm.transpose(0, 2, 1).reshape(-1, 16).astype(np.float32))
    doc.json["skins"].append({"name": "avatar", "joints": list(range(skel.joint_count)), "skeleton": 0,
                              "inverseBindMatrices": ibm_acc})
    materials = _materials(doc)
    scene_nodes = [0]
    for node_name in dict.fromkeys(p.node for p in model.parts):
        parts = [p for p in model.parts if p.node == node_name]
        mesh: dict = {"name": node_name, "primitives": [_primitive(doc, p, materials[p.name]) for p in parts]}
        if parts[0].morphs:
            mesh["weights"] = [0.0] * len(model.target_names)
            mesh["extras"] = {"targetNames": list(model.target_names)}
        doc.json["meshes"].append(mesh)
        nodes.append({"name": node_name, "mesh": len(doc.json["meshes"]) - 1, "skin": 0})
        scene_nodes.append(len(nodes) - 1)
    doc.json["scenes"].append({"name": "avatar", "nodes": scene_nodes})
    sparse_morph_targets(doc, SPARSE_RATIO)
    return doc


def write_avatar_glb(model: AvatarModel) -> bytes:
    return glb(avatar_document(model))
