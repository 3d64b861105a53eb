"""Write the avatar model as a GLB: joint nodes = skeleton joints, skinned "Body" (face morphs) and "Suit"."""

from __future__ import annotations

import numpy as np
import pygltflib as gl

from .credits import COPYRIGHT, CREDITS
from .eye_texture import eye_image
from .glb_builder import GlbBuilder
from .model import AvatarModel, Part
from .png import encode_png

# name -> (sRGB colour, roughness, double-sided); baseColorFactor is linear, converted below.
BROW_SRGB = (46, 32, 24)  # the eyebrows painted on the skin (converter/avatar/brows.py)
MATERIALS: dict[str, tuple[tuple[int, int, int], float, bool]] = {
    "skin": ((214, 163, 136), 0.62, False),
    "suit": ((52, 60, 78), 0.85, False),
    "eyes": ((255, 255, 255), 0.25, False),
    "teeth": ((226, 220, 204), 0.4, False),
    "tongue": ((176, 92, 96), 0.5, False),
    "eyelashes": ((46, 34, 28), 0.9, True),
}


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _materials(gltf: gl.GLTF2, builder: GlbBuilder) -> dict[str, int]:
    index = {}
    eye_tex = None
    for name, (srgb, rough, double) in MATERIALS.items():
        pbr = gl.PbrMetallicRoughness(
            baseColorFactor=[round(float(x), 6) for x in srgb_to_linear(srgb)] + [1.0],
            metallicFactor=0.0, roughnessFactor=rough,
        )
        if name == "eyes":
            image = builder.image_png(encode_png(eye_image()))
            gltf.samplers.append(gl.Sampler(magFilter=gl.LINEAR, minFilter=gl.LINEAR_MIPMAP_LINEAR,
                                            wrapS=gl.CLAMP_TO_EDGE, wrapT=gl.CLAMP_TO_EDGE))
            gltf.textures.append(gl.Texture(sampler=len(gltf.samplers) - 1, source=image))
            eye_tex = len(gltf.textures) - 1
            pbr.baseColorTexture = gl.TextureInfo(index=eye_tex)
        gltf.materials.append(gl.Material(name=name, pbrMetallicRoughness=pbr, doubleSided=double or None))
        index[name] = len(gltf.materials) - 1
    return index


def _primitive(builder: GlbBuilder, part: Part, material: int) -> gl.Primitive:
    count = len(part.positions)
    attrs = gl.Attributes(
        POSITION=builder.accessor(part.positions, gl.ARRAY_BUFFER, min_max=True),
        NORMAL=builder.accessor(part.normals, gl.ARRAY_BUFFER),
        TEXCOORD_0=builder.accessor(part.uvs, gl.ARRAY_BUFFER),
        JOINTS_0=builder.accessor(part.joints, gl.ARRAY_BUFFER),
        WEIGHTS_0=builder.accessor(part.weights, gl.ARRAY_BUFFER),
    )
    if part.brows is not None:  # vertex colours multiply the base colour: skin -> brow colour
        ratio = np.clip(srgb_to_linear(BROW_SRGB) / srgb_to_linear(MATERIALS[part.name][0]), 0.0, 1.0)
        rgb = 1.0 - part.brows[:, None] * (1.0 - ratio[None, :])
        rgba = np.round(np.concatenate([rgb, np.ones((count, 1))], axis=1) * 255).astype(np.uint8)
        attrs.COLOR_0 = builder.accessor(rgba, gl.ARRAY_BUFFER, normalized=True)
    targets = [
        {"POSITION": builder.sparse_vec3(count, pi, pd, min_max=True),
         "NORMAL": builder.sparse_vec3(count, ni, nd)}
        for (pi, pd), (ni, nd) in part.morphs
    ]
    return gl.Primitive(
        attributes=attrs, indices=builder.accessor(part.triangles.ravel(), gl.ELEMENT_ARRAY_BUFFER),
        material=material, mode=gl.TRIANGLES, targets=targets or None,
    )


def write_avatar_glb(model: AvatarModel) -> bytes:
    skel = model.skeleton
    gltf = gl.GLTF2(
        asset=gl.Asset(version="2.0", generator="mms-player avatar build", copyright=COPYRIGHT,
                       extras=CREDITS),
        scene=0,
    )
    builder = GlbBuilder(gltf)
    # Joint j is node j: translation = rest offset, no rotation (world-aligned identity rests).
    for j, name in enumerate(skel.names):
        children = [int(c) for c in skel.children(j)]
        gltf.nodes.append(gl.Node(name=name, translation=[float(x) for x in skel.offsets[j]],
                                  children=children or None))
    _, world = skel.rest_world()
    ibm = np.tile(np.eye(4), (skel.joint_count, 1, 1))
    ibm[:, :3, 3] = -world
    # glTF matrices are column-major: write each matrix transposed.
    ibm_acc = builder.accessor(ibm.transpose(0, 2, 1).reshape(-1, 16).astype(np.float32))
    gltf.skins.append(gl.Skin(name="avatar", joints=list(range(skel.joint_count)), skeleton=0,
                              inverseBindMatrices=ibm_acc))
    materials = _materials(gltf, builder)
    scene_nodes = [0]
    for node_name in dict.fromkeys(p.node for p in model.parts):
        parts = [p for p in model.parts if p.node == node_name]
        mesh = gl.Mesh(name=node_name, primitives=[_primitive(builder, p, materials[p.name]) for p in parts])
        if parts[0].morphs:
            mesh.weights = [0.0] * len(model.target_names)
            mesh.extras = {"targetNames": list(model.target_names)}
        gltf.meshes.append(mesh)
        gltf.nodes.append(gl.Node(name=node_name, mesh=len(gltf.meshes) - 1, skin=0))
        scene_nodes.append(len(gltf.nodes) - 1)
    gltf.scenes.append(gl.Scene(name="avatar", nodes=scene_nodes))
    return builder.glb()
