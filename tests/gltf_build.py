"""Small humanoid glTF files for tests, built with pygltflib: a Mixamo-named or VRM-named skeleton
(optionally under a scaled "Armature" node, with arbitrary rest rotations), an optional skinned box
mesh, optional VRM 1.0 / VRM Animation humanoid extensions, and animations keyed at frame times.

`world_positions(doc, frame)` evaluates a built document's joints independently of converter/ (4x4
matrices composed along the node tree), to check what the importers make of it."""

from __future__ import annotations

import numpy as np
import pygltflib as gl
from scipy.spatial.transform import Rotation

# role, parent role, rest world position (metres, Y up, facing +Z, left +X)
BODY = [
    ("hips", None, (0, 1.0, 0)),
    ("spine", "hips", (0, 1.1, 0)),
    ("chest", "spine", (0, 1.22, 0)),
    ("upperChest", "chest", (0, 1.34, 0)),
    ("neck", "upperChest", (0, 1.48, 0)),
    ("head", "neck", (0, 1.58, 0)),
]
for _s, _x in (("left", 1), ("right", -1)):
    BODY += [
        (f"{_s}Shoulder", "upperChest", (_x * 0.03, 1.45, 0)),
        (f"{_s}UpperArm", f"{_s}Shoulder", (_x * 0.17, 1.45, 0)),
        (f"{_s}LowerArm", f"{_s}UpperArm", (_x * 0.45, 1.45, 0)),
        (f"{_s}Hand", f"{_s}LowerArm", (_x * 0.70, 1.45, 0)),
        (f"{_s}UpperLeg", "hips", (_x * 0.09, 0.95, 0)),
        (f"{_s}LowerLeg", f"{_s}UpperLeg", (_x * 0.09, 0.53, 0)),
        (f"{_s}Foot", f"{_s}LowerLeg", (_x * 0.09, 0.1, 0)),
    ]
FINGERS = []
for _s, _x in (("left", 1), ("right", -1)):
    for _k, _f in enumerate(("Index", "Middle", "Ring", "Little")):
        z = 0.03 - 0.02 * _k
        FINGERS += [
            (f"{_s}{_f}Proximal", f"{_s}Hand", (_x * 0.79, 1.45, z)),
            (f"{_s}{_f}Intermediate", f"{_s}{_f}Proximal", (_x * 0.83, 1.45, z)),
            (f"{_s}{_f}Distal", f"{_s}{_f}Intermediate", (_x * 0.86, 1.45, z)),
        ]
    FINGERS += [
        (f"{_s}ThumbMetacarpal", f"{_s}Hand", (_x * 0.73, 1.44, 0.03)),
        (f"{_s}ThumbProximal", f"{_s}ThumbMetacarpal", (_x * 0.76, 1.43, 0.05)),
        (f"{_s}ThumbDistal", f"{_s}ThumbProximal", (_x * 0.78, 1.42, 0.06)),
    ]

_MIXAMO = {
    "hips": "Hips",
    "spine": "Spine",
    "chest": "Spine1",
    "upperChest": "Spine2",
    "neck": "Neck",
    "head": "Head",
    "Shoulder": "Shoulder",
    "UpperArm": "Arm",
    "LowerArm": "ForeArm",
    "Hand": "Hand",
    "UpperLeg": "UpLeg",
    "LowerLeg": "Leg",
    "Foot": "Foot",
    "ThumbMetacarpal": "HandThumb1",
    "ThumbProximal": "HandThumb2",
    "ThumbDistal": "HandThumb3",
    "Little": "Pinky",
}


def mixamo_name(role: str) -> str:
    if role in _MIXAMO:
        return "mixamorig:" + _MIXAMO[role]
    side = "Left" if role.startswith("left") else "Right"
    rest = role[len(side) :]
    if rest in _MIXAMO:
        return f"mixamorig:{side}{_MIXAMO[rest]}"
    for finger in ("Index", "Middle", "Ring", "Little"):
        if rest.startswith(finger):
            k = {"Proximal": 1, "Intermediate": 2, "Distal": 3}[rest[len(finger) :]]
            return f"mixamorig:{side}Hand{_MIXAMO.get(finger, finger)}{k}"
    raise KeyError(role)


def vroid_name(role: str) -> str:
    """Names no rig profile knows (as VRoid's J_Bip_*): roles must come from the VRM extension."""
    return "J_Bip_" + role


def build_humanoid(
    naming=lambda r: r,
    *,
    fingers: bool = True,
    root_scale: float | None = None,
    rest_seed: int | None = None,
    mesh: bool = False,
    extension: str | None = None,
    animations: dict[str, dict] | None = None,
) -> gl.GLTF2:
    """A humanoid document. animations: name -> {"frames": K, "fps": f, "seed": s, "amplitude": rad,
    "interpolation": ...}: rotation keys on every joint at k / fps, a hips translation."""
    spec = BODY + (FINGERS if fingers else [])
    roles = [r for r, _, _ in spec]
    parent = {r: p for r, p, _ in spec}
    pos = {r: np.array(p, float) for r, _, p in spec}
    rng = np.random.default_rng(rest_seed)
    rest = {
        r: (Rotation.from_rotvec(rng.uniform(-0.7, 0.7, 3)) if rest_seed is not None else Rotation.identity())
        for r in roles
    }
    scale = root_scale or 1.0
    nodes: list[gl.Node] = []
    index = {}
    offset = 1 if root_scale else 0
    world_rot = {}
    for k, r in enumerate(roles):
        p = parent[r]
        wr = (world_rot[p] if p else Rotation.identity()) * rest[r]
        world_rot[r] = wr
        if p:
            t = world_rot[p].inv().apply(pos[r] - pos[p]) / scale
        else:
            t = pos[r] / scale
        nodes.append(
            gl.Node(
                name=naming(r),
                translation=[float(v) for v in t],
                rotation=[float(v) for v in rest[r].as_quat()],
            )
        )
        index[r] = k + offset
    for r in roles:
        kids = [index[c] for c in roles if parent[c] == r]
        if kids:
            nodes[index[r] - offset].children = kids
    if root_scale:
        nodes.insert(0, gl.Node(name="Armature", scale=[root_scale] * 3, children=[index["hips"]]))
    doc = gl.GLTF2(asset=gl.Asset(version="2.0", generator="mms-player tests"), nodes=nodes, scene=0)
    scene_nodes = [0]
    blob = bytearray()

    def add(arr: np.ndarray, target: int | None = None, min_max: bool = False) -> int:
        arr = np.ascontiguousarray(arr)
        while len(blob) % 4:
            blob.append(0)
        doc.bufferViews.append(
            gl.BufferView(buffer=0, byteOffset=len(blob), byteLength=arr.nbytes, target=target)
        )
        blob.extend(arr.tobytes())
        width = 1 if arr.ndim == 1 else arr.shape[1]
        ctype = {np.float32: gl.FLOAT, np.uint16: gl.UNSIGNED_SHORT, np.uint8: gl.UNSIGNED_BYTE}[
            arr.dtype.type
        ]
        acc = gl.Accessor(
            bufferView=len(doc.bufferViews) - 1,
            componentType=ctype,
            count=len(arr),
            type={1: gl.SCALAR, 3: gl.VEC3, 4: gl.VEC4, 16: gl.MAT4}[width],
        )
        if min_max:
            acc.min = arr.reshape(len(arr), -1).min(axis=0).tolist()
            acc.max = arr.reshape(len(arr), -1).max(axis=0).tolist()
        doc.accessors.append(acc)
        return len(doc.accessors) - 1

    if mesh:  # one small box per joint, rigidly skinned to it
        joints = [index[r] for r in roles]
        verts, tris, jidx = [], [], []
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * 0.025
        faces = [
            (0, 1, 3),
            (0, 3, 2),
            (4, 6, 7),
            (4, 7, 5),
            (0, 4, 5),
            (0, 5, 1),
            (2, 3, 7),
            (2, 7, 6),
            (0, 2, 6),
            (0, 6, 4),
            (1, 5, 7),
            (1, 7, 3),
        ]
        for k, r in enumerate(roles):
            base = len(verts)
            verts += list(pos[r] + corners)
            tris += [(base + a, base + b, base + c) for a, b, c in faces]
            jidx += [k] * 8
        world = {}
        for r in roles:
            m = np.eye(4)
            m[:3, :3] = world_rot[r].as_matrix() * scale
            m[:3, 3] = pos[r]
            world[r] = m
        ibm = np.array([np.linalg.inv(world[r]).T.reshape(-1) for r in roles], np.float32)
        pos_acc = add(np.array(verts, np.float32), gl.ARRAY_BUFFER, min_max=True)
        j_acc = add(np.array([[j, 0, 0, 0] for j in jidx], np.uint16), gl.ARRAY_BUFFER)
        w_acc = add(np.tile(np.array([1, 0, 0, 0], np.float32), (len(verts), 1)), gl.ARRAY_BUFFER)
        i_acc = add(np.array(tris, np.uint16).reshape(-1), gl.ELEMENT_ARRAY_BUFFER)
        doc.skins = [gl.Skin(joints=joints, inverseBindMatrices=add(ibm))]
        doc.materials = [
            gl.Material(
                name="skin",
                pbrMetallicRoughness=gl.PbrMetallicRoughness(baseColorFactor=[0.2, 0.6, 0.9, 1.0]),
            )
        ]
        doc.meshes = [
            gl.Mesh(
                name="Boxes",
                primitives=[
                    gl.Primitive(
                        attributes=gl.Attributes(POSITION=pos_acc, JOINTS_0=j_acc, WEIGHTS_0=w_acc),
                        indices=i_acc,
                        material=0,
                    )
                ],
            )
        ]
        doc.nodes.append(gl.Node(name="BoxesMesh", mesh=0, skin=0))
        scene_nodes.append(len(doc.nodes) - 1)
    doc.scenes = [gl.Scene(nodes=scene_nodes)]
    if extension == "VRMC_vrm":
        doc.extensionsUsed = ["VRMC_vrm"]
        doc.extensions = {
            "VRMC_vrm": {
                "specVersion": "1.0",
                "meta": {
                    "name": "test avatar",
                    "version": "1",
                    "authors": ["mms-player tests"],
                    "licenseUrl": "https://vrm.dev/licenses/1.0/",
                },
                "humanoid": {"humanBones": {r: {"node": index[r]} for r in roles}},
            }
        }
    elif extension == "VRMC_vrm_animation":
        doc.extensionsUsed = ["VRMC_vrm_animation"]
        doc.extensions = {
            "VRMC_vrm_animation": {
                "specVersion": "1.0",
                "humanoid": {"humanBones": {r: {"node": index[r]} for r in roles}},
            }
        }
    for name, a in (animations or {}).items():
        _animation(doc, add, name, a, roles, index, rest, scale)
    doc.buffers = [gl.Buffer(byteLength=len(blob))]
    doc.set_binary_blob(bytes(blob))
    return doc


def _animation(doc, add, name, a, roles, index, rest, scale) -> None:
    rng = np.random.default_rng(a.get("seed", 0))
    K, fps = a.get("frames", 6), a.get("fps", 60)
    times = add(np.arange(K, dtype=np.float32) / fps, min_max=True)
    samplers, channels = [], []
    interp = a.get("interpolation", "LINEAR")
    for r in roles:
        keys = rest[r] * Rotation.from_rotvec(rng.uniform(-1, 1, (K, 3)) * a.get("amplitude", 0.4))
        q = keys.as_quat().astype(np.float32)
        if interp == "CUBICSPLINE":
            q = np.stack([np.zeros_like(q), q, np.zeros_like(q)], axis=1).reshape(-1, 4)
        samplers.append(gl.AnimationSampler(input=times, output=add(q), interpolation=interp))
        channels.append(
            gl.AnimationChannel(
                sampler=len(samplers) - 1, target=gl.AnimationChannelTarget(node=index[r], path="rotation")
            )
        )
    hips = doc.nodes[index["hips"]]
    t = np.array(hips.translation) + rng.uniform(-0.05, 0.05, (K, 3)) / scale
    samplers.append(
        gl.AnimationSampler(input=times, output=add(t.astype(np.float32)), interpolation="LINEAR")
    )
    channels.append(
        gl.AnimationChannel(
            sampler=len(samplers) - 1,
            target=gl.AnimationChannelTarget(node=index["hips"], path="translation"),
        )
    )
    doc.animations.append(gl.Animation(name=name, samplers=samplers, channels=channels))


def glb_bytes(doc: gl.GLTF2) -> bytes:
    return b"".join(doc.save_to_bytes())


def world_positions(doc: gl.GLTF2, animation: int, key: int) -> dict[str, np.ndarray]:
    """Node name -> world position at key `key` of an animation (rest where not animated)."""
    blob = doc.binary_blob()

    def acc(i):
        a = doc.accessors[i]
        v = doc.bufferViews[a.bufferView]
        w = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a.type]
        return np.frombuffer(blob, np.float32, a.count * w, v.byteOffset).reshape(a.count, w)

    trs = {
        i: [
            np.array(n.translation or [0, 0, 0], float),
            np.array(n.rotation or [0, 0, 0, 1], float),
            np.array(n.scale or [1, 1, 1], float),
        ]
        for i, n in enumerate(doc.nodes)
    }
    anim = doc.animations[animation]
    for ch in anim.channels:
        s = anim.samplers[ch.sampler]
        out = acc(s.output)
        if s.interpolation == "CUBICSPLINE":
            out = out[1::3]
        trs[ch.target.node][0 if ch.target.path == "translation" else 1] = out[key].astype(float)
    parent = {c: i for i, n in enumerate(doc.nodes) for c in (n.children or [])}
    result = {}
    for i, n in enumerate(doc.nodes):
        m, j = np.eye(4), i
        while j is not None:
            t, q, s = trs[j]
            local = np.eye(4)
            local[:3, :3] = Rotation.from_quat(q).as_matrix() * s
            local[:3, 3] = t
            m = local @ m
            j = parent.get(j)
        result[n.name] = m[:3, 3]
    return result
