"""Blender files (.blend) as sign clips: upstream's dictionary layout, one armature with one action each.

Blender itself (converter/blender/worker.py) opens each file and evaluates the action frame by frame
(any rotation mode, constraints, drivers), giving the armature object's world matrix and every pose
bone's armature-space matrix. Here those become one of our skeletons (world-aligned rests, glTF axes,
metres: the object's scale is applied) and a Motion; the bones' rest orientations are kept as a Rig
(converter/rigs/rig.py), so upstream's JSON and Blender exports use the file's own bone axes.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..blender.runner import BlenderError, run_worker
from ..face import ARKIT_BLENDSHAPES
from ..motion import Motion
from ..rigs import RigProfile, builtin_profile, builtin_profiles, detect_profile
from ..rigs.rig import Rig
from ..skeleton import Skeleton

BLENDER_AXES = ("+Z", "+X")  # Blender world: Z up; a character faces -Y, its left is +X (up, left)
_MOVED = 1e-4  # metres: a bone whose head leaves our FK by more has location or scale keys


@dataclass(frozen=True, eq=False)
class BlendClip:
    source: Path
    rig: Rig
    skeleton: Skeleton
    motion: Motion
    warnings: tuple[str, ...] = ()


def read_blend_files(files: list[Path], profile: RigProfile | None = None,
                     what: str = "") -> list[BlendClip]:
    """Every file's clip, read by one Blender process. BlenderError naming the file when one has no
    armature, no action, or cannot be read; BlenderMissingError when bpy is missing."""
    files = [Path(f) for f in files]
    with tempfile.TemporaryDirectory(prefix="mms-blend-") as tmp:
        results = run_worker({"op": "read", "files": [str(f.resolve()) for f in files], "out": tmp},
                             Path(tmp), what or str(files[0]))
        clips = []
        for f, res in zip(files, results, strict=True):
            if "error" in res:
                raise BlenderError(f"{f}: {res['error']}")
            with np.load(res["arrays"]) as arrays:
                clips.append(clip_from_arrays(dict(arrays), res, f, profile))
    return clips


def _candidates(profile: RigProfile | None) -> list[RigProfile]:
    """A user's profile alone; else the built-ins, upstream's Bone_* rig first."""
    if profile is not None:
        return [profile]
    first = builtin_profile("upstream-avasag")
    return [first, *(p for p in builtin_profiles() if p is not first)]


def _rotation_and_scale(m: np.ndarray, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3, 3) rotations and (...,) uniform scales of affine matrices (..., 4, 4)."""
    a = m[..., :3, :3]
    s = np.linalg.norm(a, axis=-2)  # column lengths
    if np.any(np.abs(s / s.mean(axis=-1, keepdims=True) - 1) > 1e-4):
        raise BlenderError(f"{where}: the armature object has a non-uniform scale; apply it in Blender "
                           "(Object > Apply > Scale) before importing")
    return a / s[..., None, :], s.mean(axis=-1)


def _orthonormal(a: np.ndarray) -> tuple[np.ndarray, float]:
    """The nearest rotations to (..., 3, 3) and the largest scale deviation found (bone scale keys)."""
    u, sv, vt = np.linalg.svd(a)
    r = u @ vt
    flip = np.linalg.det(r) < 0
    if np.any(flip):
        u[flip, :, -1] *= -1
        r = u @ vt
    return r, float(np.abs(sv - 1).max()) if sv.size else 0.0


def _left_axis(heads: np.ndarray, names: list[str], roles: dict[str, str]) -> str:
    """The signer's left in the file (Blender: Z up); +X unless the rig's arms say otherwise."""
    for a, b in (("leftUpperArm", "rightUpperArm"), ("leftShoulder", "rightShoulder"),
                 ("leftUpperLeg", "rightUpperLeg")):
        if a in roles and b in roles:
            v = heads[names.index(roles[a])] - heads[names.index(roles[b])]
            k = int(np.argmax(np.abs(v[:2])))
            return ("+" if v[k] > 0 else "-") + "XY"[k]
    return "+X"


def clip_from_arrays(arrays: dict, info: dict, source: Path, profile: RigProfile | None) -> BlendClip:
    """What the worker read (see its docstring) as a Rig, a Skeleton and a Motion."""
    from ..bvh.format import axis_matrix

    where = str(source)
    names = [str(n) for n in arrays["names"]]
    parents = [int(p) for p in arrays["parents"]]
    roots = [n for n, p in zip(names, parents, strict=True) if p < 0]
    if len(roots) != 1:
        raise BlenderError(f"{where}: the armature has {len(roots)} root bones ({', '.join(roots)}); "
                           "parent them to one root bone")
    order = _parents_first(parents)
    names = [names[j] for j in order]
    inv = {old: new for new, old in enumerate(order)}
    parents = [-1 if parents[j] < 0 else inv[parents[j]] for j in order]
    rest_local = arrays["rest"][order]  # (B, 4, 4) armature space
    pose = arrays["pose"][:, order]  # (T, B, 4, 4) armature space
    world = arrays["world"]  # (T, 4, 4) the object's world matrix per frame
    T, B = pose.shape[:2]

    obj_rot, obj_scale = _rotation_and_scale(world, where)
    # rest: the armature as placed at the first frame
    heads_w = rest_local[:, :3, 3] @ (obj_rot[0] * obj_scale[0]).T + world[0, :3, 3]
    tails_w = arrays["tails"][order] @ (obj_rot[0] * obj_scale[0]).T + world[0, :3, 3]
    rest_rot, _ = _orthonormal(rest_local[:, :3, :3])
    rest_w = obj_rot[0] @ rest_rot  # (B, 3, 3) bone axes -> Blender world

    prof = profile if profile is not None else detect_profile(names, _candidates(None))
    roles = prof.resolve(names)
    left = _left_axis(heads_w, names, roles)
    C = axis_matrix(BLENDER_AXES[0], left)
    heads = heads_w @ C.T
    offsets = heads.copy()
    offsets[1:] -= heads[np.array(parents[1:])]
    skeleton = Skeleton(names=tuple(names), parents=np.array(parents), offsets=offsets,
                        rest_rotations=np.tile([0.0, 0, 0, 1], (B, 1)), roles=roles, name=prof.name)

    pose_rot, bone_scale = _orthonormal(pose[..., :3, :3])
    W = obj_rot[:, None] @ pose_rot  # (T, B, 3, 3) Blender world
    D = C @ W @ np.swapaxes(rest_w, -1, -2)[None] @ C.T  # turn from rest, about our world axes
    Dq = Rotation.from_matrix(D.reshape(-1, 3, 3))
    par = np.array(parents)
    Dp = Rotation.from_matrix(D[:, np.maximum(par, 0)].reshape(-1, 3, 3))
    local = (Dp.inv() * Dq).as_quat().reshape(T, B, 4)
    local[:, 0] = Dq.as_quat().reshape(T, B, 4)[:, 0]
    heads_t = np.einsum("tij,tbj->tbi", world[:, :3, :3], pose[..., :3, 3]) + world[:, None, :3, 3]
    heads_t = heads_t @ C.T
    motion = Motion(skeleton=skeleton, fps=float(info["fps"]), rotations=local,
                    root_translation=heads_t[:, 0].copy(), face=np.zeros((T, len(ARKIT_BLENDSHAPES))))

    warnings = []
    if not roles:
        warnings.append(f"{where}: no known rig profile matches these bone names; no roles assigned")
    _, fk = motion.world()
    moved = np.abs(fk - heads_t).max(axis=(0, 2))
    for j in np.flatnonzero(moved > _MOVED):
        warnings.append(f"{where}: bone {names[j]!r}: location or scale keys move it by up to "
                        f"{moved[j] * 1000:.2f} mm; only the root bone's translation is kept")
    if bone_scale > 1e-3 and not np.any(moved > _MOVED):
        warnings.append(f"{where}: bones are scaled in the action; the scale is not kept")
    if info.get("other_armatures"):
        warnings.append(f"{where}: more armatures with actions ({', '.join(info['other_armatures'])}); "
                        f"read {info['armature']!r}")
    rig = Rig(name=prof.name if prof.roles else source.stem, names=tuple(names), parents=tuple(parents),
              heads=heads_w, tails=tails_w, rest=Rotation.from_matrix(rest_w).as_quat(),
              up=BLENDER_AXES[0], left=left,
              profile=prof.name if prof.roles and profile is None else None,
              description=f"read from {source.name} (armature {info['armature']!r})")
    return BlendClip(source, rig, skeleton, motion, tuple(warnings))


def _parents_first(parents: list[int]) -> list[int]:
    """An order of the bones with every parent before its children (Blender's own order mostly is)."""
    order, placed = [], set()
    pending = list(range(len(parents)))
    while pending:
        rest = []
        for j in pending:
            if parents[j] < 0 or parents[j] in placed:
                order.append(j)
                placed.add(j)
            else:
                rest.append(j)
        pending = rest
    return order
