"""FBX and .blend files of a motion, written by Blender (converter/blender/worker.py), for DCC tools.

The file holds one armature with one action (quaternion keys on every bone, the root bone's location),
at the motion's frame rate from frame 1. Its bones are those of a rig with known rest axes when there
is one (the dictionary's own, e.g. upstream's `Bone_*` rig), else the motion's own skeleton with each
bone pointing at its child (`rig_from_skeleton`). The keys are Blender's pose-bone rotations,
`R^-1 * B * R` (converter/rigs/rig.py), the same numbers upstream's JSON carries.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..blender.runner import BlenderError, run_worker
from ..motion import Motion
from ..quat import quat_inv, quat_rotate
from ..retarget import SUCCESSORS
from ..rigs import Rig, pose_basis
from ..skeleton import Skeleton

BLENDER_FORMATS = ("fbx", "blend")
_MIN_LENGTH = 0.01  # metres: Blender drops zero-length bones


def rig_from_skeleton(skeleton: Skeleton) -> Rig:
    """A Blender rig for one of our skeletons: heads at the rest joints (Blender axes: Z up, the signer
    faces -Y), each bone's y axis pointing at its child (along the role chain where there is one: the
    hand at the middle finger), leaves continuing their parent's direction."""
    from ..bvh.format import axis_matrix

    C = axis_matrix("+Z", "+X")
    _, p = skeleton.rest_world()
    heads = p @ C  # ours -> Blender (C is orthogonal)
    J = skeleton.joint_count
    kids = {j: [int(c) for c in skeleton.children(j)] for j in range(J)}
    direction = np.zeros((J, 3))
    for j in range(J):
        role = skeleton.role_of.get(skeleton.names[j])
        succ = next((skeleton.role_index(r) for r in SUCCESSORS.get(role or "", []) if skeleton.has_role(r)
                     and skeleton.role_index(r) in skeleton.descendants(j)), None)
        target = succ if succ is not None else (kids[j][0] if kids[j] else None)
        if target is not None and np.linalg.norm(heads[target] - heads[j]) > 1e-6:
            direction[j] = heads[target] - heads[j]
    lengths = np.linalg.norm(direction, axis=1)
    for j in range(J):  # parents first: leaves (and bones at their child's head) follow their parent
        if lengths[j] < 1e-6:
            par = skeleton.parents[j]
            d = direction[par] if j else np.array([0.0, 0, 1])
            direction[j] = d / max(np.linalg.norm(d), 1e-9) * max(0.5 * (lengths[par] if j else 0.1),
                                                                   _MIN_LENGTH)
            lengths[j] = np.linalg.norm(direction[j])
    rest = np.array([Rotation.align_vectors([d], [[0.0, 1.0, 0.0]])[0].as_quat() for d in direction])
    tails = heads + direction * (np.maximum(lengths, _MIN_LENGTH) / lengths)[:, None]
    return Rig(name=skeleton.name, names=tuple(skeleton.names),
               parents=tuple(int(x) for x in skeleton.parents),
               heads=heads, tails=tails, rest=rest, up="+Z", left="+X",
               description=f"bones of skeleton {skeleton.name!r}, each pointing at its child")


def blender_arrays(motion: Motion, rig: Rig) -> dict[str, np.ndarray]:
    """What the worker needs to build the armature and its action (rig axes, metres)."""
    if not rig.fits(motion.skeleton):
        from ..retarget import retarget

        motion = retarget(motion, rig.skeleton())
    basis = pose_basis(motion, rig)
    C = rig.axis_matrix
    root = motion.skeleton.index(rig.names[0])
    if root != 0:
        raise BlenderError(f"rig {rig.name!r}: its root bone {rig.names[0]!r} is not the motion's root joint")
    # the root bone's pose location: its head's displacement from rest, in the bone's rest axes
    head_t = motion.root_translation @ C  # ours -> rig axes
    moved = head_t - rig.heads[0]
    location = quat_rotate(np.broadcast_to(quat_inv(rig.rest[0]), (motion.frames, 4)), moved)
    lengths = np.maximum(np.linalg.norm(rig.tails - rig.heads, axis=1), _MIN_LENGTH)
    return {"names": np.array(rig.names), "parents": np.array(rig.parents), "heads": rig.heads,
            "rest": rig.rest, "lengths": lengths, "basis": basis, "root_location": location,
            "fps": np.array(motion.fps), "name": np.array(rig.name or "mms")}


def write_blender_file(motion: Motion, path: str | Path, rig: Rig | None = None) -> Path:
    """Write `motion` as .fbx or .blend (by the suffix of `path`); on `rig`, else on the motion's own
    skeleton. BlenderMissingError without bpy; BlenderError when Blender fails."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in BLENDER_FORMATS:
        raise ValueError(f"{path}: Blender writes .fbx or .blend, not {path.suffix!r}")
    rig = rig if rig is not None else rig_from_skeleton(motion.skeleton)
    with tempfile.TemporaryDirectory(prefix="mms-export-") as tmp:
        arrays = Path(tmp) / "motion.npz"
        np.savez(arrays, **blender_arrays(motion, rig))
        res = run_worker({"op": "write", "arrays": str(arrays), "format": fmt, "out": str(path.resolve())},
                         Path(tmp), str(path))
    if "error" in res[0]:
        raise BlenderError(f"{path}: {res[0]['error']}")
    return path
