"""Retargeting by rest-pose alignment on canonical roles (the VRM 1.0 "normalised bones" idea).

For every role both rigs have, the source bone's world rotation relative to its rest,
`D = W_src * Q_src_rest^-1` (a rotation about world axes), is applied to the target bone after an
alignment `A` that turns the target's rest bone onto the source's rest bone:

    W_tgt = D * A * Q_tgt_rest,   A: target rest direction -> source rest direction

so each target bone points where the source bone points, whatever the two rest poses (T-pose, A-pose)
and bone lengths are. A bone's direction runs from its joint to the next role along the chain that both
rigs have (hand -> middle finger base, ...), or along its own offset for leaves; hands, hips and the
spine also align a second vector (knuckles, hip or shoulder line) so the twist carries over.

Joints without a shared role (upstream metacarpals, `Bone_Root`, the avatar's `Root`, legs missing on
the source) keep their rest local rotation, or the source's local rotation when the source has a joint
of that name without a role: their children still get the source's world orientation, so a metacarpal's
bend is absorbed into the finger. The hips' displacement from rest scales by the ratio of hip heights.
Face weights and annotations are carried unchanged. Everything is batched over frames.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .motion import Motion
from .roles import ROLES
from .skeleton import Skeleton

_SPINE = ["hips", "spine", "chest", "upperChest", "neck", "head"]


def _chain_successors() -> dict[str, list[str]]:
    """role -> roles further along its chain, nearest first (the bone's direction points there)."""
    nxt: dict[str, list[str]] = {r: _SPINE[i + 1 :] for i, r in enumerate(_SPINE)}
    for side in ("left", "right"):
        arm = [
            "Shoulder",
            "UpperArm",
            "LowerArm",
            "Hand",
            "MiddleProximal",
            "MiddleIntermediate",
            "MiddleDistal",
        ]
        chains = [
            arm,
            ["UpperLeg", "LowerLeg", "Foot", "Toes"],
            ["ThumbMetacarpal", "ThumbProximal", "ThumbDistal"],
        ]
        chains += [[f"{f}Proximal", f"{f}Intermediate", f"{f}Distal"] for f in ("Index", "Ring", "Little")]
        for chain in chains:
            for i, r in enumerate(chain):
                nxt.setdefault(side + r, [side + c for c in chain[i + 1 :]])
        nxt[side + "Hand"] = [
            side + c for c in ("MiddleProximal", "RingProximal", "IndexProximal", "LittleProximal")
        ]
        nxt[side + "Shoulder"] = [side + c for c in ("UpperArm", "LowerArm", "Hand")]
    return nxt


SUCCESSORS: dict[str, list[str]] = _chain_successors()
# Second vectors (from role b to role a) that fix the twist about the bone, when both rigs have them.
_ACROSS_BODY = [("leftUpperArm", "rightUpperArm"), ("leftShoulder", "rightShoulder")]
SECONDARY: dict[str, list[tuple[str, str]]] = {
    "hips": [("leftUpperLeg", "rightUpperLeg"), *_ACROSS_BODY],
    "spine": _ACROSS_BODY,
    "chest": _ACROSS_BODY,
    "upperChest": _ACROSS_BODY,
    **{
        side + "Hand": [
            (side + "IndexProximal", side + "LittleProximal"),
            (side + "IndexProximal", side + "RingProximal"),
        ]
        for side in ("left", "right")
    },
}


def shared_roles(source: Skeleton, target: Skeleton) -> list[str]:
    return [r for r in ROLES if r in source.roles and r in target.roles]


def rest_alignment(source: Skeleton, target: Skeleton, roles: list[str]) -> Rotation:
    """Per role, A (world axes) turning the target's rest bone onto the source's rest bone."""
    _, ps = source.rest_world()
    _, pt = target.rest_world()
    common = set(roles)

    def pos(skel: Skeleton, p: np.ndarray, role: str) -> np.ndarray:
        return p[skel.role_index(role)]

    def own_offset(skel: Skeleton, p: np.ndarray, role: str) -> np.ndarray:
        j = skel.role_index(role)
        return p[j] - p[skel.parents[j]] if j > 0 else np.zeros(3)

    out = []
    for role in roles:
        succ = next((s for s in SUCCESSORS.get(role, []) if s in common), None)
        if succ is not None:
            vs = pos(source, ps, succ) - pos(source, ps, role)
            vt = pos(target, pt, succ) - pos(target, pt, role)
        else:
            vs, vt = own_offset(source, ps, role), own_offset(target, pt, role)
        if np.linalg.norm(vs) < 1e-9 or np.linalg.norm(vt) < 1e-9:
            out.append(Rotation.identity())
            continue
        a, b = [vs], [vt]
        second = next(((x, y) for x, y in SECONDARY.get(role, []) if x in common and y in common), None)
        if second is not None:
            a.append(pos(source, ps, second[0]) - pos(source, ps, second[1]))
            b.append(pos(target, pt, second[0]) - pos(target, pt, second[1]))
        weights = [np.inf, 1.0] if len(a) == 2 else None
        rot, _ = Rotation.align_vectors(np.array(a), np.array(b), weights=weights)
        out.append(rot)
    return Rotation.concatenate(out) if out else Rotation.identity(0)


def hip_height(skeleton: Skeleton) -> float:
    """Rest height of the hips above the rig's lowest joint (feet, a ground root) or above y = 0."""
    _, p = skeleton.rest_world()
    j = skeleton.role_index("hips")
    return float(p[j, 1] - min(p[:, 1].min(), 0.0))


def onto(motion: Motion, skeleton: Skeleton) -> Motion:
    """`motion` on `skeleton`: as it is when made on the same rig (names and offsets), else retargeted."""
    same = motion.skeleton.names == skeleton.names
    if same and np.allclose(motion.skeleton.offsets, skeleton.offsets, atol=1e-6):
        return motion.with_(skeleton=skeleton)
    return retarget(motion, skeleton)


def retarget(motion: Motion, target: Skeleton) -> Motion:
    """`motion` played on `target` (see the module docstring). Both skeletons need roles."""
    source = motion.skeleton
    if source is target:
        return motion
    roles = shared_roles(source, target)
    if not roles:
        raise ValueError(
            f"cannot retarget from {source.name!r} to {target.name!r}: they share no roles "
            "(apply a rig profile: converter.rigs.apply_profile)"
        )
    T, Jt = motion.frames, target.joint_count
    src_idx = np.array([source.role_index(r) for r in roles])
    tgt_idx = np.array([target.role_index(r) for r in roles])
    qs_rest, ps_rest = source.rest_world()
    qt_rest, _ = target.rest_world()
    A = rest_alignment(source, target, roles)
    # W_tgt = W_src * (Q_src_rest^-1 * A * Q_tgt_rest): one constant per role, then one batched product.
    K = Rotation.from_quat(qs_rest[src_idx]).inv() * A * Rotation.from_quat(qt_rest[tgt_idx])
    ws, wp = motion.world()
    mapped = Rotation.from_quat(ws[:, src_idx].reshape(-1, 4)) * Rotation.from_quat(
        np.tile(K.as_quat(), (T, 1))
    )

    local = target.rest_pose(T)
    for j, name in enumerate(target.names):  # unmapped joints: copy a same-named unmapped source joint
        if name not in target.role_of and name in source.index_of and name not in source.role_of:
            local[:, j] = motion.rotations[:, source.index(name)]
    world = np.empty((T, Jt, 4))
    is_mapped = np.zeros(Jt, dtype=bool)
    is_mapped[tgt_idx] = True
    world[:, tgt_idx] = mapped.as_quat().reshape(T, len(roles), 4)
    if not is_mapped[0]:
        world[:, 0] = local[:, 0]
    for level in target.levels[1:]:  # unmapped joints follow their parent rigidly (one step per level)
        free = level[~is_mapped[level]]
        if free.size:
            pq = Rotation.from_quat(world[:, target.parents[free]].reshape(-1, 4))
            lq = Rotation.from_quat(local[:, free].reshape(-1, 4))
            world[:, free] = (pq * lq).as_quat().reshape(T, free.size, 4)
    rotations = target.local_from_world(world)
    root = _root_translation(motion, target, rotations, wp, ps_rest)
    return Motion(target, motion.fps, rotations, root, motion.face.copy(), motion.annotations)


def _root_translation(
    motion: Motion, target: Skeleton, rotations: np.ndarray, src_world_p: np.ndarray, src_rest_p: np.ndarray
) -> np.ndarray:
    """Root positions that put the target's hips at the source hips' scaled displacement from rest."""
    source = motion.skeleton
    T = motion.frames
    if not (source.has_role("hips") and target.has_role("hips")):
        return np.broadcast_to(target.offsets[0], (T, 3)).copy()
    hs, ht = hip_height(source), hip_height(target)
    s = ht / hs if hs > 1e-6 and ht > 1e-6 else 1.0
    js, jt = source.role_index("hips"), target.role_index("hips")
    _, pt_rest = target.rest_world()
    want = pt_rest[jt] + s * (src_world_p[:, js] - src_rest_p[js])
    _, at_origin = target.fk(rotations, np.zeros((T, 3)))
    return want - at_origin[:, jt]
