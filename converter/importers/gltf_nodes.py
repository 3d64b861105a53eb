"""A glTF document's skeleton: the joint nodes as one of our Skeletons, with the roles the file declares.

Used for glTF/GLB/VRMA clips (converter/importers/gltf_clips.py) and for a user's avatar (the server
retargets the animation onto it). Read with pygltflib.

Which nodes: every skin joint, every node a VRM humanoid names, every node an animation moves, and
their ancestors up to the scene root, so joint 0 is a scene root whose transform is its world
transform. Each joint's rest is its node's own TRS (rotations kept, not made world-aligned), so a
local rotation of ours is exactly the node's glTF rotation. Uniform scales of ancestors are folded
into the offsets (a Mixamo armature with scale 0.01 and centimetre bones gives metres).

Roles, in this order: VRM 1.0 (`VRMC_vrm.humanoid.humanBones`), VRM Animation
(`VRMC_vrm_animation.humanoid.humanBones`), VRM 0.x (`VRM.humanoid.humanBones`, thumbs renamed to
1.0's), else the rig profile detected from the joint names (converter/rigs: Mixamo, VRM names, ...).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pygltflib as gl
from scipy.spatial.transform import Rotation

from ..rigs import RigProfile, detect_profile
from ..roles import ROLES
from ..skeleton import Skeleton

# VRM 0.x thumbs: proximal/intermediate/distal = 1.0's metacarpal/proximal/distal
_VRM0_THUMB = {"ThumbProximal": "ThumbMetacarpal", "ThumbIntermediate": "ThumbProximal"}


class GltfError(ValueError):
    """A glTF file or document that cannot be used (the message names it)."""


@dataclass(frozen=True, eq=False)
class GltfSkeleton:
    skeleton: Skeleton
    nodes: tuple[int, ...]  # glTF node index of each joint
    roles_from: str  # "VRMC_vrm", "VRMC_vrm_animation", "VRM", or the detected profile's name, or "none"
    parent_scale: np.ndarray  # (J,) accumulated uniform scale above each joint (node units -> metres)
    warnings: tuple[str, ...] = ()

    def joint_of_node(self) -> dict[int, int]:
        return {n: j for j, n in enumerate(self.nodes)}


def node_trs(node: gl.Node) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(translation, rotation xyzw, scale) of a node, from its TRS or its matrix."""
    if node.matrix is not None and len(node.matrix) == 16 and not np.allclose(node.matrix, np.eye(4).ravel()):
        m = np.array(node.matrix, float).reshape(4, 4).T  # glTF matrices are column-major
        s = np.linalg.norm(m[:3, :3], axis=0)
        r = m[:3, :3] / np.where(s > 0, s, 1)
        if np.linalg.det(r) < 0:
            s[0], r[:, 0] = -s[0], -r[:, 0]
        return m[:3, 3].copy(), Rotation.from_matrix(r).as_quat(), s
    t = np.array(node.translation if node.translation is not None else [0, 0, 0], float)
    q = np.array(node.rotation if node.rotation is not None else [0, 0, 0, 1], float)
    s = np.array(node.scale if node.scale is not None else [1, 1, 1], float)
    n = np.linalg.norm(q)
    return t, (q / n if n > 0 else np.array([0, 0, 0, 1.0])), s


def declared_roles(gltf: gl.GLTF2) -> tuple[dict[str, int], str]:
    """role -> node index from a VRM 1.0, VRM Animation or VRM 0.x humanoid; ({}, "") without one."""
    ext = gltf.extensions or {}
    for key in ("VRMC_vrm", "VRMC_vrm_animation"):
        bones = ((ext.get(key) or {}).get("humanoid") or {}).get("humanBones")
        if isinstance(bones, Mapping):
            out = {r: int(b["node"]) for r, b in bones.items()
                   if r in ROLES and isinstance(b, Mapping) and isinstance(b.get("node"), int)}
            return out, key
    bones = ((ext.get("VRM") or {}).get("humanoid") or {}).get("humanBones")
    if isinstance(bones, list):
        out = {}
        for b in bones:
            if not isinstance(b, Mapping) or not isinstance(b.get("node"), int):
                continue
            role = str(b.get("bone", ""))
            for old, new in _VRM0_THUMB.items():
                if role.endswith(old):
                    role = role[: -len(old)] + new
            if role in ROLES:
                out[role] = int(b["node"])
        return out, "VRM"
    return {}, ""


def _parents(gltf: gl.GLTF2, where: str) -> list[int]:
    parent = [-1] * len(gltf.nodes)
    for i, node in enumerate(gltf.nodes):
        for c in node.children or []:
            if not 0 <= c < len(gltf.nodes) or parent[c] != -1 or c == i:
                raise GltfError(f"{where}: node {i} has a bad or shared child {c}")
            parent[c] = i
    return parent


def _node_name(gltf: gl.GLTF2, i: int) -> str:
    return gltf.nodes[i].name or f"node{i}"


def gltf_skeleton(gltf: gl.GLTF2, where: str, extra_nodes: set[int] | frozenset[int] = frozenset(),
                  profile: RigProfile | None = None) -> GltfSkeleton:
    """The skeleton of a parsed glTF (see the module docstring). `extra_nodes`: nodes that must be joints
    (e.g. the targets of the animation channels being read)."""
    if not gltf.nodes:
        raise GltfError(f"{where}: the glTF has no nodes (no skeleton)")
    parent = _parents(gltf, where)
    declared, source = declared_roles(gltf)
    wanted = {j for s in gltf.skins or [] for j in s.joints or []} | set(declared.values()) | set(extra_nodes)
    wanted = {n for n in wanted if 0 <= n < len(gltf.nodes)}
    if not wanted:  # no skin, no humanoid: every node without a mesh or camera
        wanted = {i for i, n in enumerate(gltf.nodes) if n.mesh is None and n.camera is None}
    keep = set()
    for n in wanted:
        while n >= 0 and n not in keep:
            keep.add(n)
            n = parent[n]
    roots = sorted(n for n in keep if parent[n] < 0)
    if len(roots) != 1:
        names = ", ".join(_node_name(gltf, r) for r in roots)
        raise GltfError(f"{where}: the joints hang under {len(roots)} scene roots ({names}); one skeleton "
                        "root is needed")
    order: list[int] = []
    stack = [roots[0]]
    while stack:  # depth first, parents before children
        n = stack.pop()
        order.append(n)
        stack.extend(reversed([c for c in gltf.nodes[n].children or [] if c in keep]))
    index = {n: j for j, n in enumerate(order)}
    J = len(order)
    offsets, rests, parent_scale = np.zeros((J, 3)), np.zeros((J, 4)), np.ones(J)
    world_scale = np.ones(J)
    warnings = []
    names = []
    seen: dict[str, int] = {}
    for j, n in enumerate(order):
        t, q, s = node_trs(gltf.nodes[n])
        if np.ptp(s) > 1e-4 * max(np.abs(s).max(), 1e-9):
            warnings.append(f"{where}: node {_node_name(gltf, n)!r} has a non-uniform scale {s.tolist()}; "
                            "its mean is used")
        p = index[parent[n]] if j else -1
        parent_scale[j] = world_scale[p] if j else 1.0
        offsets[j] = t * parent_scale[j]
        rests[j] = q
        world_scale[j] = parent_scale[j] * float(np.mean(s))
        name = _node_name(gltf, n)
        if name in seen:  # three.js binds by name too: a duplicate cannot be told apart
            warnings.append(f"{where}: two nodes are named {name!r}; the second is called {name}#{n}")
            name = f"{name}#{n}"
        seen[name] = j
        names.append(name)
    parents = np.array([-1] + [index[parent[n]] for n in order[1:]])
    if declared:
        roles = {r: names[index[n]] for r, n in declared.items() if n in index}
    else:
        prof = profile if profile is not None else detect_profile(names)
        roles = prof.resolve(names)
        source = prof.name if roles else "none"
    skeleton = Skeleton(names=tuple(names), parents=parents, offsets=offsets, rest_rotations=rests,
                        roles=roles, name=source)
    return GltfSkeleton(skeleton, tuple(order), source, parent_scale, tuple(warnings))


def missing_role_warnings(skeleton: Skeleton, where: str) -> list[str]:
    """What an avatar without fingers (or other humanoid parts) will not show."""
    from ..roles import finger_roles

    out = []
    if not skeleton.roles:
        return [f"{where}: no humanoid bones recognised (neither a VRM humanoid nor a known rig's names)"]
    for side in ("left", "right"):
        if not any(r in skeleton.roles for r in finger_roles(side)):
            out.append(f"{where}: no {side} finger bones: handshapes of the {side} hand are not shown")
    for part in ("head", "neck", "rightHand", "leftHand", "rightLowerArm", "leftLowerArm"):
        if part not in skeleton.roles:
            out.append(f"{where}: no {part} bone: its motion is not shown")
    return out
